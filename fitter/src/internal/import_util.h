// Private: small checks shared by the text importers, so that every one
// reports bad rows the same way ("<file>:<line>: <problem>").
#pragma once

#include <cmath>
#include <sstream>
#include <string>

#include "hsh/direction.h"
#include "hsh/error.h"

namespace hshfit::internal {

// "<path>:<line>" for messages.
inline std::string Where(const std::string& path, int line) {
  return path + ":" + std::to_string(line);
}

[[noreturn]] inline void FailAt(const std::string& where, const std::string& what) {
  throw hsh::Error(where + ": " + what);
}

// Azimuth wrapped into [0, 2 pi); values already in range are returned
// unchanged (bit for bit).
inline double WrapPhi(double phi) {
  if (phi >= 0 && phi < 2 * hsh::kPi) return phi;
  double w = std::fmod(phi, 2 * hsh::kPi);
  if (w < 0) w += 2 * hsh::kPi;
  if (w >= 2 * hsh::kPi) w = 0;  // fmod of values just below 0 can round up
  return w;
}

// Throws unless `value` is finite; `name` is the column.
inline void CheckFinite(const std::string& where, const std::string& name, double value) {
  if (!std::isfinite(value)) FailAt(where, name + " is not finite (" + std::to_string(value) + ")");
}

// A polar angle in radians within [0, pi/2] up to hsh::kThetaTolerance;
// returns it clamped into [0, pi/2]. `degrees` only selects the unit of the
// message (the unit the file uses).
inline double CheckPolar(const std::string& where, const std::string& name, double theta,
                         bool degrees) {
  CheckFinite(where, name, theta);
  if (theta < -hsh::kThetaTolerance || theta > hsh::kPi / 2 + hsh::kThetaTolerance) {
    std::ostringstream os;
    os.precision(10);
    if (degrees)
      os << name << " = " << theta * 180 / hsh::kPi << " deg is outside [0, 90] deg";
    else
      os << name << " = " << theta << " rad is outside [0, pi/2]"
         << (theta > 2 ? " (degrees? use --degrees)" : "");
    FailAt(where, os.str());
  }
  return std::min(std::max(theta, 0.0), hsh::kPi / 2);
}

}  // namespace hshfit::internal
