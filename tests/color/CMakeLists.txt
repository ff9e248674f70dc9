# Colour management under the ACES CG config: the config is written into the build tree from
# PyPI's opencolorio in .venv (scripts/write-aces-config.py), so nothing large is committed.
add_test(NAME write_aces_config
  COMMAND ${LG_VENV_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/write-aces-config.py ${LG_ACES_CONFIG})
set_tests_properties(write_aces_config PROPERTIES FIXTURES_SETUP aces_config LABELS "color")
add_test(NAME test_color_aces
  COMMAND ${LG_VENV_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(test_color_aces PROPERTIES LABELS "color" TIMEOUT 600
  FIXTURES_REQUIRED "python_binding;aces_config"
  ENVIRONMENT "LG_ACES_CONFIG=${LG_ACES_CONFIG};OCIO=")
