# -DCFDTILES_SANITIZE=ON: ASan + UBSan for everything that is built (tests included).
if(CFDTILES_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # GCC's manual: -fsanitize=address makes -Wmaybe-uninitialized give false positives (GCC 12
  # reports them inside libstdc++'s <regex> as soon as it is used); the normal build keeps it.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
if(CFDTILES_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CFDTILES_FUZZ needs clang: cmake -DCMAKE_CXX_COMPILER=clang++ -DCFDTILES_FUZZ=ON")
  endif()
  # Instrument everything for coverage; the fuzz targets add -fsanitize=fuzzer at link time.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
