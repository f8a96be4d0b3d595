// hshfit info FILE [--json]
// Describes a measurement file, a model file, or any importable measurement
// input (CSV, PTFE, ALTA, MERL: described as imported). JSON keys: kind
// ("measurements" | "model" | "texel-models") and n_samples or
// n_coefficients (CONVENTIONS 7) plus the extras below; a spatially varying
// set (texel_set.h) adds n_texels, texel_width, texel_samples_range.
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>

#include "cli.h"
#include "cli_data.h"
#include "hsh/error.h"
#include "hshfit/importers.h"
#include "hshfit/measurement_file.h"
#include "hshfit/model_file.h"
#include "hshfit/texel_models.h"
#include "hshfit/texel_set.h"

namespace hshfit::cli {
namespace {

struct InfoOptions {
  std::string input;
  ImportFlags import;
  bool json = false;
};

constexpr double kDeg = 180.0 / hsh::kPi;
// Incidences closer than this (radians, in theta and phi) count as one.
constexpr double kIncidenceTolerance = 1e-6;

int CountIncidences(const Measurements& m) {
  std::set<std::pair<long long, long long>> seen;
  for (Eigen::Index s = 0; s < m.size(); ++s) {
    // At normal incidence the azimuth is meaningless.
    const double phi = m.x.theta_i[s] < kIncidenceTolerance ? 0.0 : m.x.phi_i[s];
    seen.insert({std::llround(m.x.theta_i[s] / kIncidenceTolerance),
                 std::llround(phi / kIncidenceTolerance)});
  }
  return static_cast<int>(seen.size());
}

nlohmann::json Range(const Eigen::VectorXd& v) { return {v.minCoeff(), v.maxCoeff()}; }

int DescribeMeasurements(const InfoOptions& o, const Measurements& m, const std::string& format) {
  const int incidences = CountIncidences(m);
  nlohmann::json j = {{"kind", "measurements"},
                      {"format", format},
                      {"n_samples", m.size()},
                      {"channels", m.channels},
                      {"quantity", ToString(m.quantity)},
                      {"source", m.source},
                      {"has_sigma", m.sigma.size() > 0},
                      {"theta_i_range", Range(m.x.theta_i)},
                      {"theta_o_range", Range(m.x.theta_o)},
                      {"n_incidences", incidences}};
  nlohmann::json values = nlohmann::json::object();
  for (int c = 0; c < m.n_channels(); ++c) values[m.channels[c]] = Range(m.value.col(c));
  j["value_range"] = values;
  std::ostringstream os;
  os.precision(4);
  os << o.input << ": measurements (" << format << "), " << m.size() << " samples, "
     << m.n_channels() << " channels:";
  for (const auto& c : m.channels) os << ' ' << c;
  os << "\n  quantity " << ToString(m.quantity) << (m.sigma.size() ? ", with sigma" : "")
     << "\n  theta_i " << m.x.theta_i.minCoeff() * kDeg << " .. " << m.x.theta_i.maxCoeff() * kDeg
     << " deg (" << incidences << " incidences), theta_o " << m.x.theta_o.minCoeff() * kDeg
     << " .. " << m.x.theta_o.maxCoeff() * kDeg << " deg\n";
  if (!m.source.empty()) os << "  source: " << m.source << "\n";
  if (format == "hdf5" && HasTexelLayout(o.input)) {
    const TexelLayout layout = ReadTexelLayout(o.input);
    std::vector<Eigen::Index> counts;
    for (Eigen::Index t = 0; t < layout.n_texels(); ++t) counts.push_back(layout.end(t) - layout.begin(t));
    std::sort(counts.begin(), counts.end());
    j["n_texels"] = layout.n_texels();
    j["texel_width"] = layout.width;
    j["texel_samples_range"] = {counts.front(), counts.back()};
    os << "  spatially varying: " << layout.n_texels() << " texels"
       << (layout.width ? " (" + std::to_string(layout.width) + " per row)" : std::string()) << ", "
       << counts.front() << " .. " << counts.back() << " samples per texel (median "
       << counts[counts.size() / 2] << ")\n";
  }
  Emit(o.json, j, os.str());
  return 0;
}

int DescribeTexelModels(const InfoOptions& o, const TexelModels& t) {
  const Model& m = t.model;
  nlohmann::json j = {{"kind", "texel-models"},
                      {"basis", hsh::ToString(m.family)},
                      {"order", m.order},
                      {"n_coefficients", m.n_coefficients()},
                      {"channels", m.channels},
                      {"target", ToString(m.target)},
                      {"solver", m.solver},
                      {"n_texels", t.n_texels()},
                      {"n_failed", t.n_failed()},
                      {"texel_width", t.width},
                      {"strings", m.strings}};
  std::ostringstream os;
  os << o.input << ": texel models, " << t.n_texels() << " texels (" << t.n_failed() << " not fitted), "
     << hsh::ToString(m.family) << " order " << m.order << ", " << m.n_coefficients() << " coefficients x "
     << m.channels.size() << " channels, target " << ToString(m.target) << ", solver " << m.solver << "\n";
  for (const auto& [k, v] : m.strings) os << "  " << k << ": " << v << "\n";
  Emit(o.json, j, os.str());
  return 0;
}

int DescribeModel(const InfoOptions& o, const Model& m) {
  nlohmann::json j = {{"kind", "model"},
                      {"basis", hsh::ToString(m.family)},
                      {"order", m.order},
                      {"n_coefficients", m.n_coefficients()},
                      {"channels", m.channels},
                      {"target", ToString(m.target)},
                      {"theta_h_warp", m.theta_h_warp},
                      {"theta_d_order", m.caps.theta_d},
                      {"phi_d_order", m.caps.phi_d},
                      {"link", ToString(m.link)},
                      {"lambda", m.lambda},
                      {"solver", m.solver},
                      {"has_covariance", m.covariance.size() > 0}};
  nlohmann::json stats = nlohmann::json::object();
  for (const auto& [k, v] : m.numbers) stats[k] = std::isfinite(v) ? nlohmann::json(v) : nullptr;
  j["stats"] = stats;
  j["strings"] = m.strings;
  std::ostringstream os;
  os << o.input << ": model, " << hsh::ToString(m.family) << " order " << m.order << ", "
     << m.n_coefficients() << " coefficients x " << m.n_channels() << " channels, target "
     << ToString(m.target) << (m.theta_h_warp != 1.0 ? ", theta_h warp " + std::to_string(m.theta_h_warp) : "")
     << (m.link != Link::kIdentity ? ", " + ToString(m.link) + " link" : "") << ", solver "
     << (m.solver.empty() ? "?" : m.solver) << ", lambda " << m.lambda << "\n";
  for (const auto& [k, v] : m.numbers) os << "  " << k << " = " << v << "\n";
  for (const auto& [k, v] : m.strings) os << "  " << k << ": " << v << "\n";
  Emit(o.json, j, os.str());
  return 0;
}

int RunInfo(const InfoOptions& o) {
  if (IsHdf5File(o.input) && o.import.quantity.empty()) {
    const std::string format = ReadFormatAttribute(o.input);
    if (format == "hsh-model") return DescribeModel(o, ReadModel(o.input));
    if (format == "hsh-measurements") return DescribeMeasurements(o, ReadMeasurements(o.input), "hdf5");
    if (format == "hsh-texel-models") return DescribeTexelModels(o, ReadTexelModels(o.input));
    throw hsh::Error(o.input + ": attribute format: '" + format +
                     "' is none of hsh-measurements, hsh-model, hsh-texel-models");
  }
  InputFormat format;
  const Measurements m = LoadMeasurements(o.input, o.import, &format);
  return DescribeMeasurements(o, m, ToString(format));
}

}  // namespace

void RegisterInfo(CLI::App& app, Runner* run) {
  auto o = std::make_shared<InfoOptions>();
  auto* sub = app.add_subcommand("info", "describe a measurement or model file");
  sub->add_option("input", o->input, "measurement file, model file, or importable input")->required();
  AddImportFlags(sub, &o->import);
  AddJsonFlag(sub, &o->json);
  sub->callback([o, run] { *run = [o] { return RunInfo(*o); }; });
}

}  // namespace hshfit::cli
