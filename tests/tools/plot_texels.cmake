# tools/plot_texels.py and texel fits against the truth (docs/TEXELS.md): a
# 16-texel Cook-Torrance roughness ramp fitted by hshfit-mpi texels (one
# process), mapped, and compared with hshfit eval --texel (1e-10) and the
# analytic truth (albedo 2 %, specular f 3 % median). A few seconds.
if(TARGET hshfit-mpi)
  add_test(NAME tools.plot_texels_quick
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/plot_texels_check.py
            $<TARGET_FILE:hshfit> $<TARGET_FILE:hshfit-mpi> ${CMAKE_CURRENT_BINARY_DIR}/plot_texels_quick)
  set_tests_properties(tools.plot_texels_quick PROPERTIES TIMEOUT 300
    ENVIRONMENT "MPLBACKEND=Agg;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()
