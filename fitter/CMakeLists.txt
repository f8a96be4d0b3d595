# fitter: measurements, I/O, synthetic data, least squares (library
# hshfit_core) and the command-line tool hshfit.
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Ceres REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 CONFIG QUIET)
# Boost.Math (header-only, Debian libboost-math-dev): the Student t quantile of
# prediction intervals; private include only, nothing exported.
find_package(Boost 1.74 REQUIRED)
# OpenBLAS (Debian libopenblas-dev) for the Gram/TSQR kernels: cblas_dsyrk,
# cblas_dgemm, LAPACK dtpqrt/dsyevd (OpenBLAS bundles LAPACK).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENBLAS REQUIRED IMPORTED_TARGET openblas)

# One concept per file, in src/<concern>/ (io, export, model, synth, solve,
# fit, select, reciprocity); private headers in src/internal/, included as
# "internal/x.h". New files are picked up on the next cmake run.
# Two libraries: hshfit_core (hshfit::fitter) fits and predicts from memory and
# needs neither HDF5 nor OpenSSL; hshfit_io (hshfit::io) is src/io and
# src/export, every file reader and writer (HDF5 measurement/model/texel
# files, importers, MERL, the texel batch, exports), on top of it.
file(GLOB_RECURSE HSHFIT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
file(GLOB_RECURSE HSHFIT_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/io/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/export/*.cpp)
list(REMOVE_ITEM HSHFIT_CORE_SOURCES ${HSHFIT_IO_SOURCES})

add_library(hshfit_core ${HSHFIT_CORE_SOURCES})
add_library(hshfit::fitter ALIAS hshfit_core)
target_include_directories(hshfit_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE src ${Boost_INCLUDE_DIRS})
target_link_libraries(hshfit_core
  PUBLIC hshfit::hsh Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE Ceres::ceres PkgConfig::OPENBLAS)
target_compile_definitions(hshfit_core PRIVATE HSHFIT_VERSION="${PROJECT_VERSION}")

add_library(hshfit_io ${HSHFIT_IO_SOURCES})
add_library(hshfit::io ALIAS hshfit_io)
target_include_directories(hshfit_io PRIVATE src ${HDF5_INCLUDE_DIRS})
target_link_libraries(hshfit_io
  PUBLIC hshfit::fitter
  PRIVATE ${HDF5_C_LIBRARIES} OpenSSL::Crypto)
target_compile_definitions(hshfit_io PRIVATE HSHFIT_VERSION="${PROJECT_VERSION}")

file(GLOB HSHFIT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(hshfit ${HSHFIT_CLI_SOURCES})
target_link_libraries(hshfit PRIVATE hshfit::io nlohmann_json::nlohmann_json)
target_compile_definitions(hshfit PRIVATE HSHFIT_VERSION="${PROJECT_VERSION}")
