# One test binary per layer (libhsh, fitter, cli), each test file mirroring
# a source file. Tests reading ../shared/data skip cleanly when it is absent.
find_package(GTest REQUIRED)
include(GoogleTest)
find_package(Boost 1.74 REQUIRED)  # Boost.Math, header-only, as a test oracle

set(HSH_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Shared measurement data (read-only)")

function(hsh_test_binary name dir)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main Boost::boost)
  # Test helpers of a layer (tests/<dir>/*_util.h) serve its subfolders too.
  # Tests of private pieces include them as "internal/x.h" (fitter/src).
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/${dir}
                             ${PROJECT_SOURCE_DIR}/fitter/src)
  target_compile_definitions(${name} PRIVATE
    HSH_SHARED_DATA="${HSH_SHARED_DATA}"
    HSHFIT_BINARY="$<TARGET_FILE:hshfit>"
    HSH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

hsh_test_binary(hsh_tests libhsh hshfit::hsh)
hsh_test_binary(fitter_tests fitter hshfit::io)
hsh_test_binary(cli_tests cli hshfit::io)
if(TARGET cli_tests)
  add_dependencies(cli_tests hshfit)
endif()

# Tests of the study and report tools (tools/study, tools/*.py): each
# tests/tools/<tool>.cmake registers its own add_test() calls, run on a
# reduced configuration with sanity checks on the numbers.
file(GLOB tool_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cmake)
foreach(t ${tool_tests})
  include(${t})
endforeach()

# Install + find_package from a separate project (cmake/hshfitInstall.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)

# The Python module (python/): pytest (python3-pytest) against the CLI.
if(TARGET hshfit_python)
  add_test(NAME python.hshfit
    COMMAND ${HSH_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.hshfit PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:hshfit_python>;HSHFIT_BINARY=$<TARGET_FILE:hshfit>")
endif()
