# tools/paper_study.py (docs/PAPER.md) on the reduced configuration of
# paper_study --quick (HSH orders <= 8, Zernike <= 12, coarse rules, 3 skin
# draws) and a few tiny half/difference fits: draws the figures into the
# build tree (never docs/) and checks the numbers for sanity: Oren-Nayar
# sigma = 0 gives e_0 = 1 to 1e-12 (constant slice), 0 <= e_N <= 1 and e_N,
# E_N non-decreasing in N, quadrature doubling changes the averaged e_N by
# < 2e-4, known-answer E_N of basis-built functions to 1e-10; and the claims
# table of issue 20 (tools/paper_claims.py) computed on these numbers, with a
# complete row per claim (basis_bench with a 0.01 s minimum time when built,
# and the reciprocity-filtering fits at isotropic-hsh order 3).
if(HSH_BUILD_STUDIES)
  set(_paper_bench)
  if(TARGET basis_bench)
    set(_paper_bench --basis-bench $<TARGET_FILE:basis_bench>)
  endif()
  add_test(NAME tools.paper_quick
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/paper_study.py --quick
                   --exe $<TARGET_FILE:paper_study> --hshfit $<TARGET_FILE:hshfit> ${_paper_bench}
                   --out-dir ${CMAKE_CURRENT_BINARY_DIR}/paper_quick)
  # A few seconds on an idle machine; about 2.5 minutes measured at load average
  # 13 (paper_study 100 s, fits 12 s, basis_bench 12 s): 600 s leaves room.
  set_tests_properties(tools.paper_quick PROPERTIES TIMEOUT 600 ENVIRONMENT "MPLBACKEND=Agg")
endif()
