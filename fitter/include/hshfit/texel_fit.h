// Fitting a spatially varying set texel by texel: each texel's samples are
// fitted on their own with Fit (fit.h), in one basis, so that texel t's
// model is exactly the model `hshfit fit` makes from texel t's samples.
#pragma once

#include <string>

#include "hshfit/fit.h"
#include "hshfit/texel_models.h"
#include "hshfit/texel_set.h"

namespace hshfit {

// Fits texels [begin, end) of the texel set at `path` (its layout read by
// ReadTexelLayout): their rows are read with one hyperslab read, then each
// texel is fitted with `options` (only channel `channel` when not empty).
// A texel whose fit fails (no or too few samples, singular problem) is
// marked failed with the message "<path>: texel t (rows a..b): <why>"; bad
// rows in the file (NaN, angles out of range) throw hsh::Error for the
// whole call, naming the file and the row. The shared model (index,
// solver) is the first fitted texel's; it stays empty (no index) when no
// texel of the range could be fitted.
TexelModels FitTexels(const std::string& path, const TexelLayout& layout, Eigen::Index begin, Eigen::Index end,
                      const FitOptions& options, const std::string& channel = "");

}  // namespace hshfit
