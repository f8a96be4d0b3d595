#include "cli_data.h"

#include "hshfit/importers.h"

namespace hshfit::cli {

Measurements LoadMeasurements(const std::string& path, const std::string& format) {
  return Import(path, InputFormatFromString(format));
}

}  // namespace hshfit::cli
