# Study programs behind docs/RESULTS.md (issue 7): each <name>.cpp here is
# one executable <name>, linked against the library only (no Ceres/HDF5
# headers beyond what hshfit_core exposes). They print CSV or JSON that the
# Python report scripts in tools/ turn into figures and tables.
file(GLOB study_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${study_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE hshfit::io)
endforeach()
