# The language bindings' tests: each compares its results with this C program's, bit for bit.
add_executable(reference_render reference_render.c)
target_link_libraries(reference_render PRIVATE lightgraph)
target_compile_options(reference_render PRIVATE ${LG_WARNINGS})
add_test(NAME write_binding_reference COMMAND reference_render ${LG_TEST_TMP}/binding_reference.bin)
set_tests_properties(write_binding_reference PROPERTIES FIXTURES_SETUP binding_reference LABELS "python;rust")

# Python: install the package into the project's venv against this build, then its pytest suite
# (run from its directory, so `import lightgraph` is the installed package).
add_test(NAME install_python_binding
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/install-python-binding.sh ${PROJECT_BINARY_DIR})
set_tests_properties(install_python_binding PROPERTIES FIXTURES_SETUP python_binding LABELS "python;reference")
add_test(NAME test_python_binding
  COMMAND ${LG_VENV_PYTHON} -m pytest -q -p no:cacheprovider .
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/bindings/python/tests)
set_tests_properties(test_python_binding PROPERTIES LABELS "python" TIMEOUT 900
  FIXTURES_REQUIRED "binding_reference;python_binding"
  ENVIRONMENT "LG_BINDING_REFERENCE=${LG_TEST_TMP}/binding_reference.bin;LG_TEST_DATA=${LG_TEST_DATA};LG_TEST_TMP=${LG_TEST_TMP}")

# The package as users install it: pip builds liblightgraph from a clean copy of the tree into a
# wheel that ships it (scikit-build-core); a render through it and the binding's suite in a fresh
# venv. Its wheel is the Blender extension's (plugins/blender/tests/test_extension.py).
set(LG_PACKAGING_WHEEL "${PROJECT_BINARY_DIR}/packaging/wheels/lightgraph-*.whl")
add_test(NAME test_python_package
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/test-python-package.sh ${PROJECT_BINARY_DIR})
set_tests_properties(test_python_package PROPERTIES LABELS "packaging;python" TIMEOUT 2400
  FIXTURES_SETUP python_wheel FIXTURES_REQUIRED binding_reference
  ENVIRONMENT "LG_BINDING_REFERENCE=${LG_TEST_TMP}/binding_reference.bin;LG_TEST_DATA=${LG_TEST_DATA};LG_TEST_TMP=${LG_TEST_TMP}")
add_test(NAME test_blender_extension
  COMMAND ${LG_VENV_PYTHON} -m pytest -q -p no:cacheprovider -W ignore::DeprecationWarning
    ${PROJECT_SOURCE_DIR}/plugins/blender/tests/test_extension.py)
set_tests_properties(test_blender_extension PROPERTIES LABELS "packaging;blender" TIMEOUT 900
  FIXTURES_REQUIRED python_wheel
  ENVIRONMENT "LG_LIGHTGRAPH_WHEEL=${LG_PACKAGING_WHEEL};LG_TEST_DATA=${LG_TEST_DATA}")

# Rust: lightgraph-sys (bindgen from the installed header, linked through pkg-config) and the
# safe lightgraph crate, against a staged install of this build.
add_test(NAME test_rust_binding
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/test-rust-binding.sh ${PROJECT_BINARY_DIR})
set_tests_properties(test_rust_binding PROPERTIES LABELS "rust" TIMEOUT 1200
  FIXTURES_REQUIRED binding_reference
  ENVIRONMENT "LG_BINDING_REFERENCE=${LG_TEST_TMP}/binding_reference.bin;LG_TEST_DATA=${LG_TEST_DATA}")

# Rust as users build it: `cargo test` in a clean copy of the tree, with lightgraph-sys's default
# `bundled` feature building the library from that copy (scripts/test-rust-package.sh).
add_test(NAME test_rust_package
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/test-rust-package.sh ${PROJECT_BINARY_DIR})
set_tests_properties(test_rust_package PROPERTIES LABELS "packaging;rust" TIMEOUT 2400
  FIXTURES_REQUIRED binding_reference
  ENVIRONMENT "LG_BINDING_REFERENCE=${LG_TEST_TMP}/binding_reference.bin;LG_TEST_DATA=${LG_TEST_DATA}")
