// Private: the half/difference reciprocal HSH families (halfdiff-hsh and
// halfdiff-hsh-aniso), built by MakeBasis. Formulas and properties are
// documented in hsh/basis.h.
#pragma once

#include <memory>

#include "hsh/basis.h"

namespace hsh::internal {

// theta_h_warp: the warp exponent gamma (basis.h), caps: the degree caps
// (normalised), both validated by MakeBasis.
std::unique_ptr<Basis> MakeHalfDiffBasis(int order, Part part, double theta_h_warp, DegreeCaps caps = {});
// Number of functions: (N+1) * sum_{p<=N} (floor(p/2)+1) (reciprocal, even q)
// or (N+1) * sum_{p<=N} floor((p+1)/2) (complement, odd q).
int HalfDiffBasisSize(int order, Part part);

std::unique_ptr<Basis> MakeHalfDiffAnisoBasis(int order, Part part, double theta_h_warp, DegreeCaps caps = {});
// Number of functions: (N+1)^2 * E_N with E_N = sum_{p<=N} #{q even, |q| <= p}
// = (N+1)(N+2)/2 - floor((N+1)/2) (reciprocal), or (N+1)^2 * O_N with
// O_N = N(N+1)/2 + floor((N+1)/2) (complement, odd q); E_N + O_N = (N+1)^2.
int HalfDiffAnisoBasisSize(int order, Part part);

}  // namespace hsh::internal
