# tools/speed_accuracy_study.py (docs/SPEED_ACCURACY.md) on its reduced
# configuration: S <= 2000, solvers qr and llt, isotropic HSH orders 2 and 6,
# one reduced --auto; --check asserts that the solvers agree, that order 6
# beats order 2 on Cook-Torrance, that times are positive and that the Pareto
# fronts are non-empty and non-dominated. Writes into the build tree only.
add_test(NAME tools.speed_accuracy_quick
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/speed_accuracy_study.py --quick --check
                 --hshfit $<TARGET_FILE:hshfit> --out ${CMAKE_CURRENT_BINARY_DIR}/speed_accuracy_quick)
# About 10 s on an idle machine; 300 s leaves room for a heavily loaded one.
set_tests_properties(tools.speed_accuracy_quick PROPERTIES LABELS "tools;study" TIMEOUT 300)
