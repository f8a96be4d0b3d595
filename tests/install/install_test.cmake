# ctest install.consumer (issue 18): `cmake --install` into a fresh prefix,
# then a separate project (tests/install/consumer) configured with
# find_package(hshfit) against it, built and run; and the exported interface
# checked for -march=native and (for hshfit::fitter) HDF5.
add_test(NAME install.consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
    -DBUILD_TYPE=$<CONFIG>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.cmake)
set_tests_properties(install.consumer PROPERTIES TIMEOUT 600)
