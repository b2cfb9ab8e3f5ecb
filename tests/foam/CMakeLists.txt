# Reader tests: parser pieces, error messages, hand-written cases in every format variant,
# and (when ../shared/testdata is there) the real OpenFOAM cases against OpenFOAM's own C field.
cfdtiles_add_gtest(foam_parser_test scanner_test.cpp dict_test.cpp lists_test.cpp errors_test.cpp
                   point_store_test.cpp)
target_link_libraries(foam_parser_test PRIVATE cfdtiles_foam ZLIB::ZLIB)
# The parser pieces are tested through their internal headers.
target_include_directories(foam_parser_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../preprocess/foam/src)

cfdtiles_add_gtest(foam_case_test case_test.cpp polyhedra_test.cpp collated_test.cpp case_writer.cpp)
target_link_libraries(foam_case_test PRIVATE cfdtiles_foam ZLIB::ZLIB)

cfdtiles_add_gtest(foam_realdata_test realdata_test.cpp)
target_link_libraries(foam_realdata_test PRIVATE cfdtiles_foam)
