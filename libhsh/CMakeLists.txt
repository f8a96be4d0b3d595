# libhsh: the basis library (single-hemisphere HSH and Zernike, reciprocal
# tensor bases, quadrature). Depends on Eigen's Core only.
add_library(hsh
  src/error.cpp
  src/legendre.cpp
  src/hsh.cpp
  src/zernike.cpp
  src/single_family.cpp
  src/basis.cpp
  src/halfdiff.cpp
  src/halfdiff_basis.cpp
  src/family.cpp
  src/quadrature.cpp
  src/scatmech.cpp
)
add_library(hshfit::hsh ALIAS hsh)
target_include_directories(hsh PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE src)
target_link_libraries(hsh PUBLIC Eigen3::Eigen)
# Eigen's object layout and allocator depend on the SIMD flags: code that
# shares Eigen objects with libhsh must agree on them. Inside this build every
# target gets -march=native (HSH_NATIVE); installed, the flag is not passed on
# (users choose their own), only the alignment that fixes the layout and the
# allocator (cmake/hshfitInstall.cmake, HSH_EIGEN_ALIGN_DEFINITIONS).
if(HSH_NATIVE)
  target_compile_options(hsh PUBLIC $<BUILD_INTERFACE:-march=native>)
endif()
