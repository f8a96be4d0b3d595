// Private to fitter/src/reciprocity*.cpp: how the report's sentences print
// numbers (4 significant digits; shares of a norm as per cent, 3 digits).
#pragma once

#include <sstream>
#include <string>

namespace hshfit::reciprocity_text {

inline std::string Number(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

inline std::string Percent(double v) {
  std::ostringstream os;
  os.precision(3);
  os << 100 * v << " %";
  return os.str();
}

}  // namespace hshfit::reciprocity_text
