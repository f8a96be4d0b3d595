// The model file (HDF5, CONVENTIONS.md section 6): root attributes
// format = "hsh-model", format_version = 1, basis, order, target, channels,
// lambda, solver, software_version, command_line, input_sha256 and the fit
// statistics of Model::numbers / Model::strings; datasets /model/index int32
// [K, 4] (n, m, p, q) and /model/coefficients float64 [K, C]; optional
// /model/covariance float64 [K, K] and /model/sigma2 float64 [C].
#pragma once

#include <string>

#include "hshfit/model.h"

namespace hshfit {

// Reads and validates (index entries belong to the named family and order);
// throws hsh::Error naming the file and the dataset or attribute.
Model ReadModel(const std::string& path);

// Atomic like WriteMeasurements: temporary file, rename on success.
void WriteModel(const std::string& path, const Model& model);

// SHA-256 of a file's bytes, lower-case hex (provenance).
std::string Sha256File(const std::string& path);

}  // namespace hshfit
