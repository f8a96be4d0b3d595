# Driver of ctest install.consumer (see install_test.cmake). Fails with a
# message naming the step.
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install test: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ok\n${out}")
endfunction()

set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

foreach(f bin/hshfit include/hsh/hsh.h include/hshfit/fit.h include/hshfit/model_export.h
          lib/cmake/hshfit/hshfitConfig.cmake lib/cmake/hshfit/hshfitTargets.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "install test: ${prefix}/${f} was not installed")
  endif()
endforeach()

# The exported interface: no -march=native, and no HDF5 for hshfit::fitter.
file(READ ${prefix}/lib/cmake/hshfit/hshfitTargets.cmake targets)
if(targets MATCHES "march=native")
  message(FATAL_ERROR "install test: -march=native leaks into hshfitTargets.cmake")
endif()
string(REGEX MATCH "set_target_properties\\(hshfit::fitter PROPERTIES[^)]*\\)" fitter_props "${targets}")
if(fitter_props STREQUAL "")
  message(FATAL_ERROR "install test: hshfit::fitter not exported")
endif()
string(TOLOWER "${fitter_props}" fitter_lower)
if(fitter_lower MATCHES "hdf5")
  message(FATAL_ERROR "install test: hshfit::fitter's interface names HDF5:\n${fitter_props}")
endif()

# Public headers must not pull in Ceres or HDF5.
file(GLOB_RECURSE headers ${prefix}/include/*.h)
foreach(h ${headers})
  file(STRINGS ${h} heavy REGEX "#include <(ceres/|hdf5|H5)")
  if(heavy)
    message(FATAL_ERROR "install test: ${h} includes a heavy header: ${heavy}")
  endif()
endforeach()

run("configure consumer" ${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/build
    -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_PREFIX_PATH=${prefix})
run("build consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/build -j2)
run("consumer_core" ${WORK_DIR}/build/consumer_core)
run("consumer_io" ${WORK_DIR}/build/consumer_io ${WORK_DIR}/model.h5)
run("installed hshfit --version" ${prefix}/bin/hshfit --version)
