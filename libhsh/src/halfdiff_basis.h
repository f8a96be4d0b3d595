// Private: the half/difference reciprocal HSH family (halfdiff-hsh), built by
// MakeBasis. Formula and properties are documented in hsh/basis.h.
#pragma once

#include <memory>

#include "hsh/basis.h"

namespace hsh::internal {

std::unique_ptr<Basis> MakeHalfDiffBasis(int order, Part part);
// Number of functions: (N+1) * sum_{p<=N} (floor(p/2)+1) (reciprocal, even q)
// or (N+1) * sum_{p<=N} floor((p+1)/2) (complement, odd q).
int HalfDiffBasisSize(int order, Part part);

}  // namespace hsh::internal
