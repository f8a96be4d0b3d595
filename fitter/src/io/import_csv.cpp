// Plain CSV import and export (importers.h).
#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "hsh/angles.h"
#include "hsh/error.h"
#include "hshfit/csv_table.h"
#include "hshfit/importers.h"
#include "internal/import_util.h"

namespace hshfit {
namespace {

constexpr const char* kAngleColumns[4] = {"theta_i", "phi_i", "theta_o", "phi_o"};
using hsh::kDegree;

bool IsAngleColumn(const std::string& name) {
  return std::find(std::begin(kAngleColumns), std::end(kAngleColumns), name) !=
         std::end(kAngleColumns);
}

bool IsSigmaColumn(const std::string& name) {
  return name == "sigma" || name.rfind("sigma_", 0) == 0;
}

}  // namespace

Measurements ImportCsv(const std::string& path, const ImportOptions& options, ImportNotes* notes) {
  using internal::Where;
  const CsvTable t = ReadCsvTable(path);
  int angle[4];
  for (int k = 0; k < 4; ++k) angle[k] = t.Column(kAngleColumns[k]);

  Measurements m;
  std::vector<int> value_cols;
  for (size_t c = 0; c < t.header.size(); ++c) {
    const std::string& h = t.header[c];
    if (IsAngleColumn(h) || IsSigmaColumn(h)) continue;
    value_cols.push_back(static_cast<int>(c));
    m.channels.push_back(h);
  }
  if (value_cols.empty())
    throw hsh::Error(path + ": no value column (need one or more columns besides theta_i, "
                            "phi_i, theta_o, phi_o and sigma)");
  // Uncertainties: "sigma" for all channels, or "sigma_<channel>" for each.
  std::vector<int> sigma_cols;
  if (t.HasColumn("sigma")) {
    sigma_cols.push_back(t.Column("sigma"));
  } else {
    for (const auto& ch : m.channels)
      if (t.HasColumn("sigma_" + ch)) sigma_cols.push_back(t.Column("sigma_" + ch));
    if (!sigma_cols.empty() && sigma_cols.size() != m.channels.size())
      throw hsh::Error(path + ": sigma_<channel> columns given for " +
                       std::to_string(sigma_cols.size()) + " of " +
                       std::to_string(m.channels.size()) + " channels (give all or none)");
  }
  const std::unordered_set<std::string> channel_set(m.channels.begin(), m.channels.end());
  for (const auto& h : t.header) {
    // Channels are the columns that are neither angles nor sigma: hashed
    // lookups keep this linear in the number of columns.
    if (h.rfind("sigma_", 0) == 0 && !channel_set.count(h.substr(6)))
      throw hsh::Error(path + ": column '" + internal::Excerpt(h) + "' names no value channel");
  }

  const Eigen::Index n = t.data.rows();
  const double unit = options.degrees ? kDegree : 1.0;
  m.x.resize(n);
  m.value.resize(n, static_cast<Eigen::Index>(value_cols.size()));
  if (!sigma_cols.empty()) m.sigma.resize(n, static_cast<Eigen::Index>(sigma_cols.size()));
  double max_abs_phi = 0;  // raw, in the file's unit (radians unless degrees)
  for (Eigen::Index r = 0; r < n; ++r) {
    const std::string where = Where(path, t.line[r]);
    double a[4];
    for (int k = 0; k < 4; ++k) {
      a[k] = t.data(r, angle[k]) * unit;
      internal::CheckFinite(where, kAngleColumns[k], a[k]);
    }
    m.x.theta_i[r] = internal::CheckPolar(where, "theta_i", a[0], options.degrees);
    max_abs_phi = std::max({max_abs_phi, std::fabs(a[1]), std::fabs(a[3])});
    m.x.phi_i[r] = internal::CheckAzimuth(where, "phi_i", a[1], options.degrees);
    m.x.theta_o[r] = internal::CheckPolar(where, "theta_o", a[2], options.degrees);
    m.x.phi_o[r] = internal::CheckAzimuth(where, "phi_o", a[3], options.degrees);
    for (size_t c = 0; c < value_cols.size(); ++c) {
      m.value(r, c) = t.data(r, value_cols[c]);
      internal::CheckFinite(where, t.header[value_cols[c]], m.value(r, c));
    }
    for (size_t c = 0; c < sigma_cols.size(); ++c) {
      m.sigma(r, c) = t.data(r, sigma_cols[c]);
      const std::string& name = t.header[sigma_cols[c]];
      internal::CheckFinite(where, name, m.sigma(r, c));
      if (m.sigma(r, c) <= 0) internal::FailAt(where, name + " must be > 0");
    }
  }
  m.quantity = Quantity::kBrdf;
  m.source = "csv " + path;
  m.Validate(path);
  internal::WarnImplausible(m, path, options.degrees, options.degrees ? -1 : max_abs_phi, notes);
  return m;
}

void ExportCsv(const std::string& path, const Measurements& m) {
  m.Validate(path);
  for (const auto& ch : m.channels) {
    if (ch.empty() || ch.find_first_of(",\"\n\r") != std::string::npos || IsAngleColumn(ch) ||
        IsSigmaColumn(ch))
      throw hsh::Error(path + ": channel name '" + ch + "' cannot be a CSV column name");
  }
  std::vector<std::string> header(std::begin(kAngleColumns), std::end(kAngleColumns));
  header.insert(header.end(), m.channels.begin(), m.channels.end());
  if (m.sigma.cols() == 1) {
    header.push_back("sigma");
  } else {
    for (Eigen::Index c = 0; c < m.sigma.cols(); ++c) header.push_back("sigma_" + m.channels[c]);
  }
  Eigen::MatrixXd data(m.size(), static_cast<Eigen::Index>(header.size()));
  data.col(0) = m.x.theta_i;
  data.col(1) = m.x.phi_i;
  data.col(2) = m.x.theta_o;
  data.col(3) = m.x.phi_o;
  data.middleCols(4, m.n_channels()) = m.value;
  if (m.sigma.size()) data.rightCols(m.sigma.cols()) = m.sigma;
  WriteCsvTable(path, header, data);
}

}  // namespace hshfit
