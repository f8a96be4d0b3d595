// The measurement file (HDF5, CONVENTIONS.md section 6): root attributes
// format = "hsh-measurements", format_version = 1, quantity, source;
// /samples/{theta_i, phi_i, theta_o, phi_o} float64 [S] radians;
// /samples/value float64 [S, C] with attribute channels; optional
// /samples/sigma float64 [S] or [S, C].
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "hshfit/measurements.h"

namespace hshfit {

// Reads and validates; throws hsh::Error naming the file and the dataset,
// attribute or row that is wrong (never a partial result).
Measurements ReadMeasurements(const std::string& path);

// Rows [begin, end) of the file, for a fit whose processes each read their
// share of the samples (HDF5 hyperslab reads: only those rows leave the
// disk). Shapes and attributes are checked for the whole file, values for
// the rows read; row numbers in messages count from the start of the file.
Measurements ReadMeasurements(const std::string& path, Eigen::Index begin, Eigen::Index end);

// The number of samples S (the length of /samples/theta_i) after checking
// the format attributes; the rest is checked when rows are read.
Eigen::Index CountMeasurements(const std::string& path);

// Validates, writes to a temporary file beside `path` and renames it over
// `path` only on success: on any error nothing at `path` changes.
void WriteMeasurements(const std::string& path, const Measurements& m);

// A further dataset /samples/<name> [S, C] beside a measurement file's own
// (eval's prediction interval: lo, hi), with numeric attributes (level).
struct ExtraSampleDataset {
  std::string name;
  Eigen::MatrixXd values;  // S x C
  std::vector<std::pair<std::string, double>> attributes;
};
// WriteMeasurements, and the extra datasets in the same atomic write.
void WriteMeasurements(const std::string& path, const Measurements& m, const std::vector<ExtraSampleDataset>& extra);

// True if `path` is an HDF5 file (by its signature).
bool IsHdf5File(const std::string& path);

// The root attribute `format` of an HDF5 file ("hsh-measurements",
// "hsh-model", ...), or "" when it has none; throws if the file is not
// readable HDF5.
std::string ReadFormatAttribute(const std::string& path);

}  // namespace hshfit
