// Private: numbers in messages and reports, formatted one way everywhere.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace hshfit::internal {

// v with 3 significant digits ("0.00123", "1.5e+08").
inline std::string Format(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

// A fraction as a percentage with 3 significant digits ("1.23 %"); "n/a"
// when not finite.
inline std::string Percent(double fraction) {
  if (!std::isfinite(fraction)) return "n/a";
  return Format(100 * fraction) + " %";
}

}  // namespace hshfit::internal
