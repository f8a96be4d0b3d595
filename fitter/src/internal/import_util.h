// Private: small checks shared by the text importers, so that every one
// reports bad rows the same way ("<file>:<line>: <problem>").
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "hsh/direction.h"
#include "hsh/error.h"
#include "hshfit/importers.h"
#include "hshfit/measurements.h"

namespace hshfit::internal {

// `path` opened for binary reading; throws hsh::Error "<path>: ..." when it
// does not exist, is a directory, or cannot be read (std::ifstream opens a
// directory and then reads nothing, which would read as an empty file).
inline std::ifstream OpenForReading(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found)
    throw hsh::Error(path + ": cannot open for reading (no such file)");
  if (status.type() == std::filesystem::file_type::directory)
    throw hsh::Error(path + ": is a directory, not a measurement file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw hsh::Error(path + ": cannot open for reading");
  return f;
}

// "<path>:<line>" for messages.
inline std::string Where(const std::string& path, int line) {
  return path + ":" + std::to_string(line);
}

[[noreturn]] inline void FailAt(const std::string& where, const std::string& what) {
  throw hsh::Error(where + ": " + what);
}

// `text` for an error message: at most kExcerptChars characters, bytes that
// are not printable ASCII shown as '?', and when cut, "..." and the full size,
// so that a 200 MB field or binary junk never floods the terminal.
constexpr size_t kExcerptChars = 40;
inline std::string Excerpt(const std::string& text) {
  std::string out;
  for (size_t k = 0; k < text.size() && k < kExcerptChars; ++k) {
    const unsigned char c = static_cast<unsigned char>(text[k]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (text.size() > kExcerptChars) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

// Azimuths beyond this magnitude (radians) are refused: a double's spacing
// there is ~2e-10 rad and grows with the magnitude (at 1e300 it exceeds 2 pi
// by far), so wrapping them into [0, 2 pi) yields no meaningful azimuth;
// angles of real files are a few turns at most.
constexpr double kMaxAbsAzimuth = 1e6;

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

// An azimuth (radians) wrapped into [0, 2 pi); throws when it is not finite
// or beyond kMaxAbsAzimuth. `unit_degrees` only selects the unit of the
// message.
inline double CheckAzimuth(const std::string& where, const std::string& name, double phi, bool unit_degrees) {
  CheckFinite(where, name, phi);
  if (std::fabs(phi) > kMaxAbsAzimuth) {
    std::ostringstream os;
    os.precision(6);
    os << name << " = " << (unit_degrees ? phi * 180 / hsh::kPi : phi) << (unit_degrees ? " deg" : " rad")
       << " is too large to be an azimuth (|phi| > 1e6 rad: wrapping it into [0, 2 pi) would give no meaningful angle)";
    FailAt(where, os.str());
  }
  return WrapPhi(phi);
}

// Appends "<path>: ..." to `notes` (when given) as a warning.
inline void Warn(ImportNotes* notes, const std::string& path, const std::string& what) {
  if (notes) notes->push_back(kImportWarning + path + ": " + what);
}

// Every polar angle below this, read with degrees, suggests radian data:
// pi/2 rad read as degrees is 1.5708 deg, and real measurements span more
// than 1.6 degrees of theta.
constexpr double kRadiansAsDegreesMax = 1.6 * hsh::kPi / 180;
// Azimuths (radians) beyond this magnitude in a file read as radians suggest
// degrees: two turns either way covers every convention ([0, 2 pi),
// [-pi, pi), a turn added by phi_o = phi_i + pi), degrees up to 360 do not.
constexpr double kDegreesAsRadiansPhi = 4 * hsh::kPi;

// Warnings for imported data that are valid but probably misread: every
// polar angle tiny although read as degrees (`degrees`), azimuths of more
// than two turns although read as radians (`max_abs_phi`: the largest raw
// |phi| of the file; < 0 when unknown), a channel whose values are all
// negative (a BRDF is >= 0).
inline void WarnImplausible(const Measurements& m, const std::string& path, bool degrees, double max_abs_phi,
                            ImportNotes* notes) {
  if (m.size() == 0) return;
  if (degrees && m.x.theta_i.maxCoeff() < kRadiansAsDegreesMax && m.x.theta_o.maxCoeff() < kRadiansAsDegreesMax)
    Warn(notes, path,
         "every theta_i and theta_o is below 1.6 deg although read as degrees: the angles look like radians "
         "(import without degrees)");
  if (!degrees && max_abs_phi > kDegreesAsRadiansPhi) {
    std::ostringstream os;
    os.precision(6);
    os << "azimuths up to " << max_abs_phi << " rad (more than two turns) although read as radians: they look "
       << "like degrees (they were wrapped modulo 2 pi)";
    Warn(notes, path, os.str());
  }
  for (int c = 0; c < m.n_channels(); ++c)
    if ((m.value.col(c).array() < 0).all())
      Warn(notes, path,
           "every value of channel '" + m.channels[c] + "' is negative: a BRDF is >= 0 (a flipped sign?)");
}

}  // namespace hshfit::internal
