#include "cli_data.h"

#include "hshfit/measurement_file.h"

namespace hshfit::cli {

Measurements LoadMeasurements(const std::string& path, const std::string& format) {
  // TODO(importers): dispatch non-HDF5 formats once the importers land.
  (void)format;
  return ReadMeasurements(path);
}

}  // namespace hshfit::cli
