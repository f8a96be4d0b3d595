# hshfit-mpi: one fit spread over MPI ranks (each reads and accumulates its
# share of the samples; the sums are combined and solved once), and a batch
# mode fitting many files across ranks. Optional: skipped without MPI.
find_package(MPI COMPONENTS CXX)
if(NOT MPI_CXX_FOUND)
  message(STATUS "MPI (C++) not found: hshfit-mpi is not built")
  return()
endif()
find_package(nlohmann_json REQUIRED)
find_package(CLI11 CONFIG QUIET)

file(GLOB HSHFIT_MPI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(hshfit-mpi ${HSHFIT_MPI_SOURCES})
target_link_libraries(hshfit-mpi PRIVATE hshfit::io MPI::MPI_CXX nlohmann_json::nlohmann_json)
target_compile_definitions(hshfit-mpi PRIVATE HSHFIT_VERSION="${PROJECT_VERSION}")
