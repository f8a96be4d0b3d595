# pytest of the Python tools' logic (tests/tools/**/*_test.py: the paper
# claims' verdict rules, hshtools' CLI client and report writer, the pure parts
# of fitter_report.py and model_selection_study.py). The test
# files are listed explicitly, and the list must not be empty, so pytest
# cannot exit with 5 (no tests collected); -p no:cacheprovider keeps it from
# writing .pytest_cache into the source tree. Needs Debian's python3-pytest
# (tools/setup.sh); without it the test is not registered, with a warning.
file(GLOB_RECURSE _pytest_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*_test.py)
if(NOT _pytest_files)
  message(FATAL_ERROR "tests/tools/pytest.cmake: no tests/tools/**/*_test.py files")
endif()
execute_process(COMMAND /usr/bin/python3 -c "import pytest" RESULT_VARIABLE _pytest_missing
                OUTPUT_QUIET ERROR_QUIET)
if(_pytest_missing)
  message(WARNING "python3-pytest not installed (tools/setup.sh): tools.pytest not registered")
else()
  add_test(NAME tools.pytest
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${_pytest_files})
  # About 5 s; 120 s leaves room for a loaded machine.
  set_tests_properties(tools.pytest PROPERTIES TIMEOUT 120 ENVIRONMENT "MPLBACKEND=Agg")
endif()
