#include "validators.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "hsh/error.h"

namespace hshfit::cli {
namespace {

std::string Number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// The value as a double, or NaN when it is not one number.
double Parse(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return (end == s.c_str() || *end) ? NAN : v;
}

}  // namespace

namespace {

// A finite number between lo and hi, each end included or not.
CLI::Validator FiniteRange(double lo, double hi, bool lo_closed, bool hi_closed) {
  const std::string range =
      std::string(lo_closed ? "[" : "(") + Number(lo) + ", " + Number(hi) + (hi_closed ? "]" : ")");
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        const double v = Parse(s);
        if (std::isfinite(v) && (lo_closed ? v >= lo : v > lo) && (hi_closed ? v <= hi : v < hi)) return "";
        return "'" + s + "' is not a finite number in " + range;
      },
      "FINITE in " + range);
}

}  // namespace

CLI::Validator FiniteIn(double lo, double hi) { return FiniteRange(lo, hi, true, true); }
CLI::Validator FiniteBetween(double lo, double hi) { return FiniteRange(lo, hi, false, false); }
CLI::Validator FiniteAbove(double lo, double hi) { return FiniteRange(lo, hi, false, true); }

CLI::Validator Unsigned() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        if (!s.empty() && s.find_first_not_of("0123456789") == std::string::npos) return "";
        return "'" + s + "' is not a whole number >= 0";
      },
      "UINT");
}

CLI::Validator NameOf(const std::function<void(const std::string&)>& parse) {
  return CLI::Validator(
      [parse](std::string& s) -> std::string {
        try {
          parse(s);
          return "";
        } catch (const hsh::Error& e) {
          return e.what();
        }
      },
      "NAME");
}

}  // namespace hshfit::cli
