// Private to the CLI: loading measurements from any supported file.
#pragma once

#include <string>

#include "hshfit/measurements.h"

namespace hshfit::cli {

// HDF5 measurement files directly; other formats through the importers.
Measurements LoadMeasurements(const std::string& path, const std::string& format = "auto");

}  // namespace hshfit::cli
