# A separate project using the installed hshfit package the way a user would
# (tests/install/install_test.cmake builds it against `cmake --install`).
cmake_minimum_required(VERSION 3.20)
project(hshfit_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(hshfit 0.1 CONFIG REQUIRED)

# Fit and predict from memory: hshfit::fitter only (no HDF5 in its link interface).
add_executable(consumer_core consumer_core.cpp)
target_link_libraries(consumer_core PRIVATE hshfit::fitter)
# Model files: hshfit::io.
add_executable(consumer_io consumer_io.cpp)
target_link_libraries(consumer_io PRIVATE hshfit::io)
