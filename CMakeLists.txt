cmake_minimum_required(VERSION 3.20)
project(hshfit VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HSH_NATIVE "Optimise for the build machine (-march=native)" ON)
option(HSH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HSH_BUILD_TESTS "Build the test suite" ON)
option(HSH_BUILD_BENCHMARKS "Build the Google Benchmark programs in tools/bench" ON)
option(HSH_BUILD_STUDIES "Build the study programs in tools/study (docs/RESULTS.md)" ON)

# GCC 12 reports false -Wmaybe-uninitialized positives inside Eigen's AVX-512
# kernels (_mm512_undefined_pd); they would drown real warnings.
add_compile_options(-Wall -Wextra -Wno-maybe-uninitialized)
if(HSH_NATIVE)
  add_compile_options(-march=native)
endif()
if(HSH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

add_subdirectory(libhsh)
add_subdirectory(fitter)
add_subdirectory(fitter/mpi)

# Install rules, CMake package, Python module (issue 18).
include(cmake/hshfitInstall.cmake)
option(HSH_BUILD_PYTHON "Build the Python module hshfit (needs pybind11)" ON)
if(HSH_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(HSH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HSH_BUILD_BENCHMARKS)
  add_subdirectory(tools/bench)
endif()
if(HSH_BUILD_STUDIES)
  add_subdirectory(tools/study)
endif()
