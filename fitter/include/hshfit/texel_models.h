// Models of a spatially varying BRDF: one reciprocal model per texel, all in
// one basis (family, order, target, channels), as fitted from a texel set
// (texel_set.h) by FitTexels (texel_fit.h).
//
// File (HDF5), root attribute format = "hsh-texel-models", format_version =
// 1; the root attributes and /model/index of the model file (CONVENTIONS.md
// section 6: basis, order, target, channels, lambda, solver, provenance),
// shared by every texel, and per texel t of T:
//   /texels/coefficients  float64 [T, K C]: coefficient k of channel c at
//                         (t, k C + c); NaN in the rows of failed texels;
//   /texels/ok            int32 [T]: 1 fitted, 0 failed (too few samples,
//                         singular problem: the fit's message is reported
//                         when fitting, not stored);
//   /texels/n_samples     int32 [T];
//   /texels/lambda        float64 [T]: the Tikhonov weight used (GCV may
//                         choose one per texel);
//   /texels/train_rms, /texels/train_rel_rms  float64 [T, C] (CONVENTIONS 5);
//   /texels/min_value, /texels/albedo_max, /texels/far_fraction  float64 [T]:
//                         the physical checks of the texel's model
//                         (physical_checks.h; NaN when not run), optional;
//   /texels attribute width: as in the texel set (0: not an image).
// The covariance (T K^2 numbers) and the other statistics of a single model
// file (condition, rank, dof, energies) are not kept.
#pragma once

#include <string>
#include <vector>

#include "hshfit/model.h"

namespace hshfit {

struct TexelModels {
  // The shared part: family, order, target, index, channels, solver,
  // provenance strings. Its coefficients are empty.
  Model model;
  // These rows describe texels [first_texel, first_texel + n_texels()) of
  // the set: a slice while fitting in parts, the whole set (first_texel = 0)
  // in a file.
  Eigen::Index first_texel = 0;
  Eigen::MatrixXd coefficients;  // T x K C
  Eigen::VectorXi ok, n_samples;  // T
  Eigen::VectorXd lambda;         // T
  Eigen::MatrixXd train_rms, train_rel_rms;  // T x C
  // Physical checks per texel (NaN when not run or the texel failed).
  Eigen::VectorXd min_value, albedo_max, far_fraction;  // T
  std::vector<std::string> errors;  // T: why the texel failed, "" when ok (not in the file)
  int width = 0;

  Eigen::Index n_texels() const { return ok.size(); }
  Eigen::Index n_failed() const { return ok.size() - ok.sum(); }
  // Texel t (counted from first_texel) as an ordinary model, for eval and
  // plots; throws hsh::Error when it failed or is out of range.
  Model Texel(Eigen::Index t) const;
};

// Slices of consecutive texels (in order, each starting where the previous
// ends) joined into one; throws hsh::Error when they do not join or their
// bases differ.
TexelModels JoinTexelModels(const std::vector<TexelModels>& slices);

// Atomic (temporary file, rename on success); the models must be the whole
// set. Throws hsh::Error naming the file.
void WriteTexelModels(const std::string& path, const TexelModels& models);

// Reads and validates (shapes agree, index belongs to the basis, fitted
// texels have finite coefficients); throws naming the file and dataset.
TexelModels ReadTexelModels(const std::string& path);

}  // namespace hshfit
