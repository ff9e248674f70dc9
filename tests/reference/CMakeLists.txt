# Our single scattering against Mitsuba 3 (scalar_rgb, volpath max_depth 2), through the Python
# binding and lightgraph.mitsuba. A few minutes at most; the trade study is bench/trade.
add_test(NAME test_reference_mitsuba
  COMMAND ${LG_VENV_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(test_reference_mitsuba PROPERTIES LABELS "reference" TIMEOUT 900
  FIXTURES_REQUIRED python_binding
  ENVIRONMENT "LG_TEST_DATA=${LG_TEST_DATA}")
