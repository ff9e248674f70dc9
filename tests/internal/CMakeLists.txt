# White-box tests of parts of the core, compiled from their sources.
add_executable(test_shortest_paths test_shortest_paths.cpp ${PROJECT_SOURCE_DIR}/lib/graph/shortest_paths.cpp)
target_include_directories(test_shortest_paths PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(test_shortest_paths PRIVATE PkgConfig::CMOCKA)
target_compile_options(test_shortest_paths PRIVATE ${LG_WARNINGS})
add_test(NAME test_shortest_paths COMMAND test_shortest_paths)
set_tests_properties(test_shortest_paths PROPERTIES LABELS "c" TIMEOUT 300 FIXTURES_REQUIRED cloud_graph
  ENVIRONMENT "LG_TEST_TMP=${LG_TEST_TMP}")

# The layout check of OpenVDB files against files OpenVDB writes (links OpenVDB).
add_executable(test_vdb_layout test_vdb_layout.cpp ${PROJECT_SOURCE_DIR}/lib/volume/vdb_layout.cpp)
target_include_directories(test_vdb_layout PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(test_vdb_layout PRIVATE PkgConfig::CMOCKA OpenVDB::openvdb TBB::tbb)
target_compile_options(test_vdb_layout PRIVATE ${LG_WARNINGS})
add_test(NAME test_vdb_layout COMMAND test_vdb_layout)
set_tests_properties(test_vdb_layout PROPERTIES LABELS "c" TIMEOUT 300 ENVIRONMENT "LG_TEST_TMP=${LG_TEST_TMP}")

# Tests of header-only parts of the core.
function(lg_header_test name)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(${name} PRIVATE PkgConfig::CMOCKA)
  target_compile_options(${name} PRIVATE ${LG_WARNINGS})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "c" TIMEOUT 60)
endfunction()
lg_header_test(test_density_response)  # the calibration's density response
lg_header_test(test_phase)  # the phase function: normalisation, mean cosine, sampling against evaluation

# The calibration's kernel sums on a lattice against direct sums (links TBB for the blur).
add_executable(test_kernel_lattice test_kernel_lattice.cpp ${PROJECT_SOURCE_DIR}/lib/core/context.cpp)
target_include_directories(test_kernel_lattice PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(test_kernel_lattice PRIVATE PkgConfig::CMOCKA TBB::tbb)
target_compile_options(test_kernel_lattice PRIVATE ${LG_WARNINGS})
add_test(NAME test_kernel_lattice COMMAND test_kernel_lattice)
set_tests_properties(test_kernel_lattice PROPERTIES LABELS "c" TIMEOUT 60)

# The dense density of hosts' MSG lookups against the tree sampler (links OpenVDB).
add_executable(test_dense_density test_dense_density.cpp ${PROJECT_SOURCE_DIR}/lib/volume/dense_grid.cpp)
target_include_directories(test_dense_density PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(test_dense_density PRIVATE PkgConfig::CMOCKA OpenVDB::openvdb TBB::tbb)
target_compile_options(test_dense_density PRIVATE ${LG_WARNINGS})
add_test(NAME test_dense_density COMMAND test_dense_density)
set_tests_properties(test_dense_density PROPERTIES LABELS "c" TIMEOUT 300)

# The rays' flat walk over a mask's bricks against OpenVDB's VolumeRayIntersector (header-only).
add_executable(test_brick_spans test_brick_spans.cpp)
target_include_directories(test_brick_spans PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(test_brick_spans PRIVATE PkgConfig::CMOCKA OpenVDB::openvdb TBB::tbb)
target_compile_options(test_brick_spans PRIVATE ${LG_WARNINGS})
add_test(NAME test_brick_spans COMMAND test_brick_spans)
set_tests_properties(test_brick_spans PROPERTIES LABELS "c" TIMEOUT 300)

# The emission grid lg_msg_write_with_emission writes, read back with OpenVDB (public API).
add_executable(test_emission_grid test_emission_grid.cpp)
target_link_libraries(test_emission_grid PRIVATE lightgraph PkgConfig::CMOCKA OpenVDB::openvdb TBB::tbb)
target_compile_options(test_emission_grid PRIVATE ${LG_WARNINGS})
add_test(NAME test_emission_grid COMMAND test_emission_grid)
set_tests_properties(test_emission_grid PROPERTIES LABELS "c" TIMEOUT 300 ENVIRONMENT "LG_TEST_TMP=${LG_TEST_TMP}")

# Image files without OpenImageIO in the process, and the OpenImageIO plugin loaded on demand.
add_executable(test_image_files test_image_files.cpp ${PROJECT_SOURCE_DIR}/lib/image/exr.cpp
  ${PROJECT_SOURCE_DIR}/lib/image/image_io.cpp ${PROJECT_SOURCE_DIR}/lib/image/plugin_loader.cpp
  ${PROJECT_SOURCE_DIR}/lib/image/color.cpp)
target_include_directories(test_image_files PRIVATE ${PROJECT_SOURCE_DIR}/lib ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(test_image_files PRIVATE PkgConfig::CMOCKA OpenEXR::OpenEXR PkgConfig::OCIO ${CMAKE_DL_LIBS})
target_compile_options(test_image_files PRIVATE ${LG_WARNINGS})
add_dependencies(test_image_files lightgraph_oiio)
add_test(NAME test_image_files COMMAND test_image_files)
set_tests_properties(test_image_files PROPERTIES LABELS "c" TIMEOUT 120
  ENVIRONMENT "LG_TEST_TMP=${LG_TEST_TMP};LIGHTGRAPH_IMAGE_PLUGIN=$<TARGET_FILE:lightgraph_oiio>")

# Light-cache and MSG files rewritten with OpenVDB and read back (public API).
add_executable(test_grown_files test_grown_files.cpp)
target_link_libraries(test_grown_files PRIVATE lightgraph PkgConfig::CMOCKA OpenVDB::openvdb TBB::tbb)
target_compile_options(test_grown_files PRIVATE ${LG_WARNINGS})
add_test(NAME test_grown_files COMMAND test_grown_files)
set_tests_properties(test_grown_files PROPERTIES LABELS "c" TIMEOUT 120 ENVIRONMENT "LG_TEST_TMP=${LG_TEST_TMP}")

# Tests of the core's internals, with its own objects linked in (traceProbes and the calibration
# are internal; the public API builds the scene). hidden.map keeps the executable's copies of
# OpenVDB's inline functions out of its dynamic symbols: exported, they interposed libopenvdb's
# own and openvdb::initialize() crashed.
function(lg_core_test name)
  add_executable(${name} ${name}.cpp $<TARGET_OBJECTS:lightgraph_objects>)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/lib ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(${name} PRIVATE PkgConfig::CMOCKA OpenVDB::openvdb TBB::tbb OpenEXR::OpenEXR
    PkgConfig::OCIO ${CMAKE_DL_LIBS})
  target_compile_options(${name} PRIVATE ${LG_WARNINGS})
  target_link_options(${name} PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/hidden.map")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "c" TIMEOUT 120)
endfunction()
lg_core_test(test_probe_placement)  # where the bake's probes sit, against closed forms on a ball
lg_core_test(test_probe_tails)      # the calibration's spreading of heavy-tailed probes
