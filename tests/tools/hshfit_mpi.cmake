# hshfit-mpi (issue 8, item 5): one fit across 2 ranks equals the
# single-process fit to 1e-12 (llt, tsqr), bad rows are reported once, and
# the batch mode fits the good files and names the bad one. Runs mpirun with
# 2 ranks (--oversubscribe); a few seconds.
if(TARGET hshfit-mpi)
  find_program(HSH_MPIRUN NAMES mpirun mpiexec)
  if(HSH_MPIRUN)
    add_test(NAME tools.hshfit_mpi
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/hshfit_mpi_check.py
              $<TARGET_FILE:hshfit> $<TARGET_FILE:hshfit-mpi> ${HSH_MPIRUN}
              ${CMAKE_CURRENT_BINARY_DIR}/hshfit_mpi_check)
    set_tests_properties(tools.hshfit_mpi PROPERTIES TIMEOUT 300
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  endif()
endif()
