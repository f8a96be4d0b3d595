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
add_library(hsh::hsh ALIAS hsh)
target_include_directories(hsh PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE src)
target_link_libraries(hsh PUBLIC Eigen3::Eigen)
# Eigen's object layout depends on the SIMD flags: users of libhsh must be
# compiled with the same ones, so -march=native is part of its interface.
if(HSH_NATIVE)
  target_compile_options(hsh PUBLIC -march=native)
endif()
