# Reader tests: parser pieces, error messages, hand-written cases in every format variant,
# and (when ../shared/testdata is there) the real OpenFOAM cases against OpenFOAM's own C field.
cfdtiles_add_gtest(foam_case_test case_test.cpp polyhedra_test.cpp case_writer.cpp)
target_link_libraries(foam_case_test PRIVATE cfdtiles_foam ZLIB::ZLIB)

cfdtiles_add_gtest(foam_realdata_test realdata_test.cpp)
target_link_libraries(foam_realdata_test PRIVATE cfdtiles_foam)
