find_package(Threads REQUIRED)


# One cmocka executable per area of the public C API; each is a ctest test labelled "c".
function(lg_c_test name)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE lightgraph PkgConfig::CMOCKA m Threads::Threads)
  target_compile_options(${name} PRIVATE ${LG_WARNINGS})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "c" TIMEOUT 600
    ENVIRONMENT "LG_TEST_DATA=${LG_TEST_DATA};LG_TEST_TMP=${LG_TEST_TMP};LG_FIXTURES=${LG_FIXTURE_DIR};LG_REGRESSIONS=${PROJECT_SOURCE_DIR}/tests/fuzz/regressions")
endfunction()

lg_c_test(test_physics)
lg_c_test(test_volume)
set_tests_properties(test_volume PROPERTIES FIXTURES_REQUIRED vdb_fixtures)
lg_c_test(test_api)
lg_c_test(test_render)

# Image round trips read the files back with OpenImageIO itself.
add_executable(test_image_io test_image_io.cpp)
target_link_libraries(test_image_io PRIVATE lightgraph OpenImageIO::OpenImageIO PkgConfig::CMOCKA)
target_compile_options(test_image_io PRIVATE ${LG_WARNINGS})
add_test(NAME test_image_io COMMAND test_image_io)
set_tests_properties(test_image_io PROPERTIES LABELS "c" TIMEOUT 120
  ENVIRONMENT "LG_TEST_TMP=${LG_TEST_TMP};OCIO=")
lg_c_test(test_multiple)
# Its default bakes trace 32768 probes each: under TSan beside test_physics (make test-tsan, -j2)
# that took over 600 s (362 s alone).
set_tests_properties(test_multiple PROPERTIES FIXTURES_SETUP cloud_graph TIMEOUT 1200)
lg_c_test(test_extremes)
lg_c_test(test_concurrency)
lg_c_test(test_color)
set_tests_properties(test_color PROPERTIES ENVIRONMENT "LG_TEST_TMP=${LG_TEST_TMP};OCIO=")
