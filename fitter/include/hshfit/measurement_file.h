// The measurement file (HDF5, CONVENTIONS.md section 6): root attributes
// format = "hsh-measurements", format_version = 1, quantity, source;
// /samples/{theta_i, phi_i, theta_o, phi_o} float64 [S] radians;
// /samples/value float64 [S, C] with attribute channels; optional
// /samples/sigma float64 [S] or [S, C].
#pragma once

#include <string>

#include "hshfit/measurements.h"

namespace hshfit {

// Reads and validates; throws hsh::Error naming the file and the dataset,
// attribute or row that is wrong (never a partial result).
Measurements ReadMeasurements(const std::string& path);

// Validates, writes to a temporary file beside `path` and renames it over
// `path` only on success: on any error nothing at `path` changes.
void WriteMeasurements(const std::string& path, const Measurements& m);

// True if `path` is an HDF5 file (by its signature).
bool IsHdf5File(const std::string& path);

// The root attribute `format` of an HDF5 file ("hsh-measurements",
// "hsh-model", ...), or "" when it has none; throws if the file is not
// readable HDF5.
std::string ReadFormatAttribute(const std::string& path);

}  // namespace hshfit
