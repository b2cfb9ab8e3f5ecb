# Tests of tools/synth (cfdtiles-synth), run against the built executable in CFDTILES_BIN_DIR.
foreach(t synth_mesh_test synth_case_test)
  cfdtiles_add_gtest(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE cfdtiles_synth_analytic ZLIB::ZLIB)
  add_dependencies(${t} cfdtiles-synth)
endforeach()
