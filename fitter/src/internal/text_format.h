// Private: numbers in messages and reports, formatted one way everywhere.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace hshfit::internal {

// v with `digits` significant digits ("0.00123", "1.5e+08").
inline std::string Format(double v, int digits = 3) {
  std::ostringstream os;
  os.precision(digits);
  os << v;
  return os.str();
}

// 4 significant digits: the numbers in the reciprocity report's sentences.
inline std::string Number(double v) { return Format(v, 4); }

// A fraction as a percentage with 3 significant digits ("1.23 %"); "n/a"
// when not finite.
inline std::string Percent(double fraction) {
  if (!std::isfinite(fraction)) return "n/a";
  return Format(100 * fraction) + " %";
}

}  // namespace hshfit::internal
