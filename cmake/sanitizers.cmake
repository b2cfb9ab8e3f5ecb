# -DCFDTILES_SANITIZE=ON: ASan + UBSan for everything that is built (tests included).
if(CFDTILES_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # With -fsanitize=address, GCC 12 reports -Wmaybe-uninitialized inside libstdc++'s <regex>
  # (std::function moved in its automaton), which is not our code nor a real use of an
  # uninitialised value; the normal build keeps the warning.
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
