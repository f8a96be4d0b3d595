// Private to hshfit-mpi: one fit of one measurement file across all MPI
// ranks, equal to Fit() of the whole file up to the order of additions.
//
// Rank r of R reads rows [r ceil(S/R), (r+1) ceil(S/R)) of the file (HDF5
// hyperslab reads), accumulates its FitSums (normal equations for llt/ldlt,
// an R factor for tsqr), and the sums are combined: normal equations added
// (reduce to rank 0 + broadcast), R factors gathered to rank 0 and merged in
// rank order by TsqrCombine (QR of the stacked R's), then broadcast. Every
// rank then runs the same SolveFitSums; its residual pass broadcasts rank
// 0's coefficients, each rank sums its own rows, the sums are reduced. The
// physical checks run on rank 0 with the coverage samples gathered from all
// ranks (the same rows a single-process fit uses).
#pragma once

#include <string>

#include "hshfit/fit.h"

namespace hshfit::mpi {

struct DistributedFitTimes {
  double read_s = 0, accumulate_s = 0, combine_s = 0;  // max over ranks
};

// Collective. `channel` empty: all channels. Throws hsh::Error (on every
// rank, with the same message) when any rank fails.
FitReport DistributedFit(const std::string& path, const FitOptions& options, const std::string& channel,
                         DistributedFitTimes* times);

}  // namespace hshfit::mpi
