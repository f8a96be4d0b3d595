# tools/plot_model.py (issue 7, item 4): the self-test synthesises small
# files with hshfit, fits them, draws every figure at low resolution into the
# build directory (never docs/) and checks: the numpy analytic BRDFs against
# hshfit synth (1e-12), an in-span model's rendered sphere against the truth
# (1e-6), valid PNGs, and the bad-input behaviour. A few seconds.
add_test(NAME tools.plot_model_quick
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/plot_model.py --check
          -o ${CMAKE_CURRENT_BINARY_DIR}/plot_model_quick --hshfit $<TARGET_FILE:hshfit>)
set_tests_properties(tools.plot_model_quick PROPERTIES TIMEOUT 300 ENVIRONMENT "MPLBACKEND=Agg")
