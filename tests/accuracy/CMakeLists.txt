# Tests of the accuracy tool: unit tests of its library, and the extreme-input tests that run
# the real binaries (cfdtiles-synth -> cfdtiles-preprocess build -> accuracy).
if(NOT TARGET cfdtiles_accuracy)
  return()
endif()

cfdtiles_add_gtest(test_accuracy_stats test_accuracy_stats.cpp)
target_link_libraries(test_accuracy_stats PRIVATE cfdtiles_accuracy)
cfdtiles_add_gtest(test_accuracy_flag_sampler test_accuracy_flag_sampler.cpp)
target_link_libraries(test_accuracy_flag_sampler PRIVATE cfdtiles_accuracy)

add_library(cfdtiles_accuracy_testing STATIC case_writer.cpp run_tool.cpp)
target_link_libraries(cfdtiles_accuracy_testing PUBLIC nlohmann_json::nlohmann_json cfdtiles_test_subprocess PRIVATE cfdtiles_warnings)
target_compile_definitions(cfdtiles_accuracy_testing PRIVATE CFDTILES_BIN_DIR="${CMAKE_BINARY_DIR}/bin")

# The binaries the extreme tests run must be built first.
set(accuracy_tools cfdtiles-preprocess cfdtiles-synth)

foreach(t test_accuracy_extremes test_accuracy_values test_accuracy_accumulation test_accuracy_flag_aware
          test_accuracy_derived)
  cfdtiles_add_gtest(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE cfdtiles_accuracy_testing cfdtiles_shared)
  add_dependencies(${t} ${accuracy_tools})
endforeach()
# analytic.hpp: the exact fields cfdtiles-synth writes; cfdtiles_tiler: the accumulator fed
# directly with 10^7 values.
target_include_directories(test_accuracy_accumulation PRIVATE ${CMAKE_SOURCE_DIR}/tools/synth)
target_link_libraries(test_accuracy_accumulation PRIVATE cfdtiles_tiler)
