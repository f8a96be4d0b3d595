# Install rules and the CMake package (CONVENTIONS 8): `cmake --install build
# --prefix P` installs libhsh and the fitter libraries, their public headers,
# the hshfit CLI and P/lib/cmake/hshfit/hshfitConfig.cmake, so that
#   find_package(hshfit CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE hshfit::fitter)   # or hshfit::hsh, hshfit::io
# works from another project (tested by tests/install, ctest install.consumer).
#
# Targets: hshfit::hsh (bases, Eigen only), hshfit::fitter (fit and predict
# from memory; no HDF5), hshfit::io (files: HDF5 measurement/model files,
# importers, MERL, exports). The libraries are static and position-independent;
# their private dependencies (Ceres, OpenBLAS, HDF5, OpenSSL) are found again
# by hshfitConfig.cmake for the link.
#
# -march=native (HSH_NATIVE) is never exported. What users must share with the
# libraries is Eigen's alignment (it decides the layout of fixed-size members
# and which allocator frees a matrix made inside the library), so the exported
# interface defines EIGEN_MAX_ALIGN_BYTES and EIGEN_MAX_STATIC_ALIGN_BYTES to
# the values this build was compiled with.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Eigen's alignment under this build's flags, read from a probe program.
set(_probe_dir ${CMAKE_BINARY_DIR}/eigen_align_probe)
file(WRITE ${_probe_dir}/probe.cpp
  "#include <Eigen/Core>\n#include <cstdio>\n"
  "int main() { std::printf(\"%d;%d\", int(EIGEN_MAX_ALIGN_BYTES), int(EIGEN_MAX_STATIC_ALIGN_BYTES)); }\n")
set(_probe_flags "")
if(HSH_NATIVE)
  set(_probe_flags -march=native)
endif()
try_run(_probe_run _probe_compile ${_probe_dir}/build ${_probe_dir}/probe.cpp
  COMPILE_DEFINITIONS ${_probe_flags}
  LINK_LIBRARIES Eigen3::Eigen
  CXX_STANDARD 17
  RUN_OUTPUT_VARIABLE _probe_out)
if(NOT _probe_compile OR NOT _probe_run EQUAL 0 OR NOT _probe_out MATCHES "^[0-9]+;[0-9]+$")
  message(FATAL_ERROR "hshfit: could not determine Eigen's alignment (probe output '${_probe_out}')")
endif()
list(GET _probe_out 0 HSH_EIGEN_MAX_ALIGN)
list(GET _probe_out 1 HSH_EIGEN_MAX_STATIC_ALIGN)
message(STATUS "hshfit: exported Eigen alignment ${HSH_EIGEN_MAX_ALIGN} (static ${HSH_EIGEN_MAX_STATIC_ALIGN})")
target_compile_definitions(hsh INTERFACE
  $<INSTALL_INTERFACE:EIGEN_MAX_ALIGN_BYTES=${HSH_EIGEN_MAX_ALIGN}>
  $<INSTALL_INTERFACE:EIGEN_MAX_STATIC_ALIGN_BYTES=${HSH_EIGEN_MAX_STATIC_ALIGN}>)

foreach(t hsh hshfit_core hshfit_io)
  target_include_directories(${t} INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
set_target_properties(hsh PROPERTIES EXPORT_NAME hsh)
set_target_properties(hshfit_core PROPERTIES EXPORT_NAME fitter)
set_target_properties(hshfit_io PROPERTIES EXPORT_NAME io)

install(TARGETS hsh hshfit_core hshfit_io EXPORT hshfitTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS hshfit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/libhsh/include/hsh ${PROJECT_SOURCE_DIR}/fitter/include/hshfit
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")

set(HSH_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hshfit)
install(EXPORT hshfitTargets NAMESPACE hshfit:: DESTINATION ${HSH_CMAKE_INSTALL_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/hshfitConfig.cmake.in
  ${CMAKE_BINARY_DIR}/hshfitConfig.cmake INSTALL_DESTINATION ${HSH_CMAKE_INSTALL_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/hshfitConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/hshfitConfig.cmake ${CMAKE_BINARY_DIR}/hshfitConfigVersion.cmake
  DESTINATION ${HSH_CMAKE_INSTALL_DIR})
