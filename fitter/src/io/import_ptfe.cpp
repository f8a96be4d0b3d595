// NIST PTFE CSV import (importers.h; ../shared/data/ptfe-nist/NOTES.md).
#include <cmath>
#include <map>
#include <tuple>

#include "hsh/angles.h"
#include "hsh/error.h"
#include "hshfit/csv_table.h"
#include "hshfit/importers.h"
#include "internal/import_util.h"

namespace hshfit {
namespace {

using hsh::kDegree;

// A direction of the PTFE sample frame in degrees, a negative polar angle
// meaning |theta| at azimuth + 180 degrees, as a hemisphere direction.
hsh::Direction FromPtfeAngles(const std::string& where, const char* name, double theta_deg,
                              double phi_deg) {
  double phi = phi_deg;
  if (theta_deg < 0) {
    theta_deg = -theta_deg;
    phi += 180.0;
  }
  hsh::Direction d;
  d.theta = internal::CheckPolar(where, name, theta_deg * kDegree, true);
  d.phi = internal::CheckAzimuth(where, name == std::string("thetai") ? "phi" : "phir", phi * kDegree, true);
  return d;
}

// The first of `names` present in the header.
int AnyColumn(const CsvTable& t, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (t.HasColumn(n)) return t.Column(n);
  return t.Column(*names.begin());  // throws naming the first
}

}  // namespace

Measurements ImportPtfe(const std::string& path, ImportNotes* notes) {
  const CsvTable t = ReadCsvTable(path);
  const int c_lambda = t.Column("lambda");
  const int c_ti = t.Column("thetai");
  const int c_pi = AnyColumn(t, {"phi", "phii"});
  const int c_to = t.Column("thetar");
  const int c_po = t.Column("phir");
  const int c_f = AnyColumn(t, {"f_r11", "fr11"});

  // Geometry key: the four angles exactly as written, so rows of different
  // wavelengths match only when the file gives them the same geometry.
  using Key = std::tuple<double, double, double, double>;
  std::vector<std::string> channels;           // in order of appearance
  std::vector<std::map<Key, Eigen::Index>> rows_of;  // per channel: key -> table row
  std::vector<Key> geometry;                    // sample order: first channel's rows
  for (Eigen::Index r = 0; r < t.data.rows(); ++r) {
    const std::string where = internal::Where(path, t.line[r]);
    for (int c : {c_lambda, c_ti, c_pi, c_to, c_po, c_f})
      internal::CheckFinite(where, t.header[c], t.data(r, c));
    const double lambda_um = t.data(r, c_lambda);
    if (lambda_um <= 0) internal::FailAt(where, "lambda must be > 0 (micrometres)");
    const std::string name = std::to_string(std::lround(lambda_um * 1000.0)) + "nm";
    size_t ch = 0;
    while (ch < channels.size() && channels[ch] != name) ++ch;
    if (ch == channels.size()) {
      channels.push_back(name);
      rows_of.emplace_back();
    }
    const Key key{t.data(r, c_ti), t.data(r, c_pi), t.data(r, c_to), t.data(r, c_po)};
    if (!rows_of[ch].emplace(key, r).second)
      internal::FailAt(where, "geometry repeated at " + name);
    if (ch == 0) geometry.push_back(key);
  }
  for (size_t ch = 1; ch < channels.size(); ++ch) {
    if (rows_of[ch].size() != geometry.size())
      throw hsh::Error(path + ": wavelength " + channels[ch] + " has " +
                       std::to_string(rows_of[ch].size()) + " geometries, " + channels[0] +
                       " has " + std::to_string(geometry.size()) +
                       " (the wavelengths must share the same geometries)");
  }

  Measurements m;
  const Eigen::Index n = static_cast<Eigen::Index>(geometry.size());
  m.x.resize(n);
  m.value.resize(n, static_cast<Eigen::Index>(channels.size()));
  for (Eigen::Index s = 0; s < n; ++s) {
    const Key& key = geometry[s];
    const Eigen::Index r0 = rows_of[0].at(key);
    const std::string where = internal::Where(path, t.line[r0]);
    m.x.set(s, FromPtfeAngles(where, "thetai", std::get<0>(key), std::get<1>(key)),
            FromPtfeAngles(where, "thetar", std::get<2>(key), std::get<3>(key)));
    for (size_t ch = 0; ch < channels.size(); ++ch) {
      const auto it = rows_of[ch].find(key);
      if (it == rows_of[ch].end())
        internal::FailAt(where, "geometry of this " + channels[0] + " row is missing at " +
                                    channels[ch] + " (the wavelengths must share the same geometries)");
      m.value(s, static_cast<Eigen::Index>(ch)) = t.data(it->second, c_f);
    }
  }
  m.channels = channels;
  m.quantity = Quantity::kBrdf;
  m.source = "NIST PTFE " + path;
  m.Validate(path);
  internal::WarnImplausible(m, path, true, -1, notes);
  return m;
}

}  // namespace hshfit
