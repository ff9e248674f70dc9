pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
set(LG_TEST_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Directory of the shared test volumes")
set(LG_TEST_TMP "${CMAKE_CURRENT_BINARY_DIR}/tmp")
file(MAKE_DIRECTORY ${LG_TEST_TMP})

# Small VDB files for the error-path tests, generated at test time (ctest fixture).
set(LG_FIXTURE_DIR "${CMAKE_CURRENT_BINARY_DIR}/fixtures")
add_executable(make_vdb_fixtures fixtures/make_vdb_fixtures.cpp)
target_link_libraries(make_vdb_fixtures PRIVATE OpenVDB::openvdb)
add_test(NAME make_vdb_fixtures COMMAND ${CMAKE_COMMAND} -E make_directory ${LG_FIXTURE_DIR})
add_test(NAME write_vdb_fixtures COMMAND make_vdb_fixtures ${LG_FIXTURE_DIR})
set_tests_properties(make_vdb_fixtures PROPERTIES FIXTURES_SETUP vdb_dir LABELS "c")
set_tests_properties(write_vdb_fixtures PROPERTIES FIXTURES_SETUP vdb_fixtures FIXTURES_REQUIRED vdb_dir LABELS "c")

set(LG_VENV_PYTHON "${PROJECT_SOURCE_DIR}/.venv/bin/python")
# The ACES CG config, written into the build tree by the aces_config fixture (tests/color).
set(LG_ACES_CONFIG "${CMAKE_CURRENT_BINARY_DIR}/color/aces_cg.ocio")
add_subdirectory(c)
add_subdirectory(internal)
add_subdirectory(bindings)
add_subdirectory(reference)
add_subdirectory(color)

# The header compiles as C99 and as C++17, pedantic and warning-free.
add_library(header_check OBJECT header/header_c99.c header/header_cxx17.cpp)
target_include_directories(header_check PRIVATE ${PROJECT_SOURCE_DIR}/include)
set_source_files_properties(header/header_c99.c PROPERTIES COMPILE_OPTIONS "-std=c99;-pedantic;-Wall;-Wextra;-Werror")
set_source_files_properties(header/header_cxx17.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17;-pedantic;-Wall;-Wextra;-Werror")

# The ABI guard: exports, SONAME and abidiff against abi/ (scripts/check-abi.sh).
add_test(NAME abi_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-abi.sh ${PROJECT_BINARY_DIR})
set_tests_properties(abi_check PROPERTIES LABELS "abi" TIMEOUT 300)

# The command line, driven from pytest in the project's venv (scripts/install-deps.sh makes it).
add_test(NAME test_cli COMMAND ${LG_VENV_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/cli)
set_tests_properties(test_cli PROPERTIES LABELS "cli" TIMEOUT 900 FIXTURES_REQUIRED "python_binding;aces_config"
  ENVIRONMENT "LIGHTGRAPH_CLI=$<TARGET_FILE:lightgraph_cli>;LG_TEST_DATA=${LG_TEST_DATA};LG_ACES_CONFIG=${LG_ACES_CONFIG};OCIO=")

# The Blender add-on, headless (PyPI bpy), against Cycles on the CPU.
add_test(NAME test_blender_addon
  COMMAND ${LG_VENV_PYTHON} -m pytest -q -p no:cacheprovider -W ignore::DeprecationWarning ${PROJECT_SOURCE_DIR}/plugins/blender/tests
    --ignore=${PROJECT_SOURCE_DIR}/plugins/blender/tests/test_extension.py)
set_tests_properties(test_blender_addon PROPERTIES LABELS "blender" TIMEOUT 900
  FIXTURES_REQUIRED python_binding ENVIRONMENT "LG_TEST_DATA=${LG_TEST_DATA}")
