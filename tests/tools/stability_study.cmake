# tools/stability_study.py on the reduced configuration of the stability
# study (stability_study --quick, seconds): renders the report into a
# temporary directory (never docs/) and checks the numbers for sanity
# (condition grows with order on few-incidence samples, normal equations
# lose more than QR at the ill-conditioned end, Huber beats plain least
# squares with 10 % outliers, recurrences accurate to 1e-12 at order 30, ...).
if(HSH_BUILD_STUDIES)
  find_package(Python3 COMPONENTS Interpreter)
  set(_stability_python /usr/bin/python3)
  if(NOT EXISTS ${_stability_python})
    set(_stability_python ${Python3_EXECUTABLE})
  endif()
  add_test(NAME tools.stability_quick
           COMMAND ${_stability_python} ${PROJECT_SOURCE_DIR}/tools/stability_study.py --quick --check
                   --exe $<TARGET_FILE:stability_study>)
  set_tests_properties(tools.stability_quick PROPERTIES TIMEOUT 300)
endif()
