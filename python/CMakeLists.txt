# The Python module `hshfit` (issue 18, CONVENTIONS 8), with pybind11 from
# Debian (python3-pybind11) for Debian's python3 (which has numpy). Installed
# into P/lib/python3/dist-packages: PYTHONPATH=P/lib/python3/dist-packages.
# The module is a shared object linking the static libraries, so they are
# built position-independent when it is on (HSH_BUILD_PYTHON).
set(HSH_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python interpreter the module is built for")
set(Python_EXECUTABLE ${HSH_PYTHON})
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found (Debian python3-pybind11): the Python module is not built")
  return()
endif()
find_package(nlohmann_json REQUIRED)
set_target_properties(hsh hshfit_core hshfit_io PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The report is the library's `fit --json` object (hshfit/report_json.h).
pybind11_add_module(hshfit_python MODULE hshfit_module.cpp)
set_target_properties(hshfit_python PROPERTIES OUTPUT_NAME hshfit)
target_link_libraries(hshfit_python PRIVATE hshfit::io nlohmann_json::nlohmann_json)
target_compile_definitions(hshfit_python PRIVATE HSHFIT_VERSION="${PROJECT_VERSION}")

set(HSH_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING "Python module install directory (relative to the prefix)")
install(TARGETS hshfit_python LIBRARY DESTINATION ${HSH_PYTHON_INSTALL_DIR})

# Its pytest suite (tests/python) is registered in tests/CMakeLists.txt (ctest python.hshfit).
