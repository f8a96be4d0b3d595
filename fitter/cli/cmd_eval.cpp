// hshfit eval MODEL.h5 MEASUREMENTS [-o PRED.csv|PRED.h5] [--channel NAME] [--json]
// hshfit eval MODEL.h5 --grid N -o PRED.csv   (isotropic: theta_i x theta_o x dphi grid)
// hshfit eval MODELS.h5 SET.h5 --texel T ...   (texel T of a texel-models file, at
//   texel T's samples of a texel set; either may be an ordinary file)
// Predictions (always BRDF values) with standard errors and prediction
// intervals (--level, default 0.95; PredictInterval, model_evaluation.h) where
// the model has a covariance, and the CONVENTIONS 5 errors per channel (and
// their mean), with the intervals' coverage of the measured values.
#include <cmath>
#include <iostream>
#include <sstream>

#include "cli.h"
#include "cli_data.h"
#include "validators.h"
#include "hsh/error.h"
#include "hshfit/csv_table.h"
#include "hshfit/error_measures.h"
#include "hshfit/measurement_file.h"
#include "hshfit/memory_budget.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/model_file.h"
#include "hshfit/texel_models.h"
#include "hshfit/texel_set.h"

namespace hshfit::cli {
namespace {

struct EvalOptions {
  std::string model, input, output, channel;
  ImportFlags import;
  int grid = 0;
  long long texel = -1;  // texel of a texel-models file / texel set (-1: none)
  double max_theta_deg = 90;
  double level = 0.95;  // of the prediction interval
  bool json = false;
};

bool EndsWith(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

hsh::DirectionPairs Grid(int n, bool isotropic) {
  hsh::DirectionPairs x;
  const double d = hsh::kPi / 2 / n;
  std::vector<std::pair<hsh::Direction, hsh::Direction>> g;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < (isotropic ? n + 1 : 4 * n); ++c) {
        const double dphi = isotropic ? hsh::kPi * c / n : 2 * hsh::kPi * c / (4 * n);
        g.push_back({{(a + 0.5) * d, 0.0}, {(b + 0.5) * d, dphi}});
      }
  x.resize(static_cast<Eigen::Index>(g.size()));
  for (size_t k = 0; k < g.size(); ++k) x.set(k, g[k].first, g[k].second);
  return x;
}

bool IsTexelModels(const std::string& path) {
  return IsHdf5File(path) && ReadFormatAttribute(path) == "hsh-texel-models";
}
bool IsTexelSet(const std::string& path) { return IsHdf5File(path) && HasTexelLayout(path); }

// The model to evaluate: the model file, or texel o.texel of a
// texel-models file (texel_models.h).
Model LoadModel(const EvalOptions& o) {
  if (o.texel >= 0 && !IsTexelModels(o.model) && (o.input.empty() || !IsTexelSet(o.input)))
    throw hsh::Error(o.model + ": --texel " + std::to_string(o.texel) + " needs a texel-models file or a texel set " +
                     "(docs/TEXELS.md), and " + (o.input.empty() ? "this is an ordinary model file"
                                                                 : "neither this nor " + o.input + " is one"));
  if (IsTexelModels(o.model)) {
    const TexelModels models = ReadTexelModels(o.model);
    if (o.texel < 0)
      throw hsh::Error(o.model + ": a texel-models file (" + std::to_string(models.n_texels()) +
                       " texels): choose one with --texel T");
    try {
      return models.Texel(o.texel);
    } catch (const hsh::Error& e) {
      throw hsh::Error(o.model + ": " + e.what());
    }
  }
  return ReadModel(o.model);
}

// The samples: the input file, or only texel o.texel's rows of a texel set.
Measurements LoadSamples(const EvalOptions& o) {
  if (o.texel < 0) return LoadMeasurements(o.input, o.import);
  if (!IsTexelSet(o.input)) return LoadMeasurements(o.input, o.import);
  const TexelLayout layout = ReadTexelLayout(o.input);
  if (o.texel >= layout.n_texels())
    throw hsh::Error(o.input + ": texel " + std::to_string(o.texel) + " is out of range (the set has " +
                     std::to_string(layout.n_texels()) + " texels)");
  if (layout.begin(o.texel) == layout.end(o.texel))
    throw hsh::Error(o.input + ": texel " + std::to_string(o.texel) + " has no samples");
  return ReadMeasurements(o.input, layout.begin(o.texel), layout.end(o.texel));
}

// Throws naming the model file and the first sample where `v` (predictions
// or their standard errors, `what`) is not finite: nothing non-finite is
// ever written or reported with exit status 0.
void CheckFinite(const Eigen::MatrixXd& v, const std::string& what, const std::string& model,
                 const std::string& cause) {
  for (Eigen::Index c = 0; c < v.cols(); ++c)
    for (Eigen::Index s = 0; s < v.rows(); ++s)
      if (!std::isfinite(v(s, c)))
        throw hsh::Error(model + ": " + what + " of channel " + std::to_string(c) + " at sample " +
                         std::to_string(s) + " is " + std::to_string(v(s, c)) + " (" + cause + ")");
}

// A model whose numbers cannot give finite, meaningful predictions is
// refused before evaluation: coefficients not finite, a covariance with a
// negative or non-finite variance (not a covariance; its standard errors
// would silently read 0 or NaN), a negative noise variance.
void CheckModelNumbers(const Model& m, const std::string& path) {
  if (!m.coefficients.allFinite()) throw hsh::Error(path + ": /model/coefficients: not all finite");
  for (Eigen::Index k = 0; k < m.covariance.rows() && k < m.covariance.cols(); ++k)
    if (!(m.covariance(k, k) >= 0) || !std::isfinite(m.covariance(k, k)))
      throw hsh::Error(path + ": /model/covariance: diagonal entry " + std::to_string(k) + " is " +
                       std::to_string(m.covariance(k, k)) + ", not a variance (the matrix is not positive semi-definite)");
  for (Eigen::Index c = 0; c < m.sigma2.size(); ++c)
    if (!(m.sigma2[c] >= 0) || !std::isfinite(m.sigma2[c]))
      throw hsh::Error(path + ": the noise variance of channel " + std::to_string(c) + " is " +
                       std::to_string(m.sigma2[c]) + ", not a variance");
}

int RunEval(const EvalOptions& o) {
  if (!o.output.empty()) RefuseOverwritingInput(o.output, {o.model, o.input});
  Model model = LoadModel(o);
  CheckModelNumbers(model, o.model);
  if (!o.channel.empty()) {
    int c = -1;
    for (int k = 0; k < model.n_channels(); ++k)
      if (model.channels[k] == o.channel) c = k;
    if (c < 0) throw hsh::Error(o.model + ": the model has no channel '" + o.channel + "'");
    model.coefficients = Eigen::MatrixXd(model.coefficients.col(c));
    model.channels = {o.channel};
    if (model.sigma2.size()) model.sigma2 = Eigen::VectorXd::Constant(1, model.sigma2[c]);
    if (model.noise.size()) model.noise = Eigen::MatrixXd(model.noise.row(c));
    if (model.se_inflation.size()) model.se_inflation = Eigen::VectorXd::Constant(1, model.se_inflation[c]);
  }
  const int C = model.n_channels();
  Measurements data;
  const bool on_grid = o.input.empty();
  if (on_grid) {
    if (o.grid <= 0) throw CLI::ValidationError("eval needs a measurement file or --grid N");
    if (o.output.empty()) throw CLI::ValidationError("eval --grid needs -o OUTPUT");
    // The grid's pairs (twice while built), predictions, standard errors and
    // the output table, as doubles, plus ~25 bytes of CSV text per field.
    const bool iso = hsh::IsIsotropic(model.family);
    const double pairs = double(o.grid) * o.grid * (iso ? o.grid + 1 : 4 * o.grid);
    const double fields = 4 + 5.0 * C;
    CheckMemory(o.output, "eval --grid " + std::to_string(o.grid) + " (" + std::to_string(static_cast<long long>(pairs)) +
                              " direction pairs x " + std::to_string(C) + " channels)",
                pairs * (64 + 16 * fields + (EndsWith(o.output, ".csv") ? 25 * fields : 0)));
    data.x = Grid(o.grid, iso);
  } else {
    data = LoadSamples(o);
    if (o.max_theta_deg < 90) {
      // Score only samples away from grazing (CONVENTIONS 5: near theta = 90
      // degrees microfacet BRDFs are unbounded and dominate every norm).
      const double lim = o.max_theta_deg * hsh::kPi / 180;
      std::vector<Eigen::Index> keep;
      for (Eigen::Index s = 0; s < data.size(); ++s)
        if (data.x.theta_i[s] <= lim && data.x.theta_o[s] <= lim) keep.push_back(s);
      if (keep.empty()) throw hsh::Error(o.input + ": no samples with theta_i, theta_o <= " + std::to_string(o.max_theta_deg) + " degrees");
      data = data.Rows(keep);
    }
  }
  // Intervals wherever the model allows them (a covariance; a noise model, or
  // the constant-noise fallback of an older unweighted model, with a note).
  Eigen::MatrixXd pred, se, lo, hi;
  const std::string no_interval = PredictionIntervalUnavailable(model);
  if (no_interval.empty()) {
    PredictionInterval iv = PredictInterval(model, data.x, o.level);
    pred = std::move(iv.prediction);
    se = std::move(iv.standard_error);
    lo = std::move(iv.lo);
    hi = std::move(iv.hi);
    if (!iv.note.empty()) std::cerr << "hshfit: note: " << o.model << ": " << iv.note << "\n";
  } else {
    pred = PredictBrdf(model, data.x);
    se = PredictionStandardError(model, data.x);
    if (se.size()) std::cerr << "hshfit: note: " << o.model << ": no prediction intervals: " << no_interval << "\n";
  }
  CheckFinite(pred, "the prediction", o.model, "coefficients too large for double arithmetic?");
  CheckFinite(se, "the standard error", o.model, "a covariance that is not positive semi-definite?");
  CheckFinite(lo, "the prediction interval", o.model, "a noise model too large for double arithmetic?");
  CheckFinite(hi, "the prediction interval", o.model, "a noise model too large for double arithmetic?");

  // Model channel c is compared with the data channel of the same name (or
  // the only one).
  std::vector<int> data_col(C, -1);
  Eigen::MatrixXd truth;
  if (!on_grid) {
    truth = data.BrdfValues();
    for (int c = 0; c < C; ++c) {
      if (C == 1 && data.n_channels() == 1) {
        data_col[c] = 0;
        if (model.channels[0] != data.channels[0])
          std::cerr << "hshfit: warning: " << o.input << ": comparing the model's only channel '" << model.channels[0]
                    << "' with the data's only channel '" << data.channels[0] << "' (the names differ)\n";
        continue;
      }
      for (int k = 0; k < data.n_channels(); ++k)
        if (data.channels[k] == model.channels[c]) data_col[c] = k;
      if (data_col[c] < 0)
        throw hsh::Error(o.input + ": no channel '" + model.channels[c] + "' to compare with the model's");
    }
  }

  nlohmann::json j;
  j["n_samples"] = data.size();
  if (lo.size()) j["level"] = o.level;
  std::ostringstream h;
  h.precision(4);
  h << "model " << o.model << " (" << ToString(model.family) << " order " << model.order << ") at "
    << data.size() << " samples\n";
  if (!on_grid) {
    ErrorMeasures mean;
    double mean_coverage = 0;
    for (int c = 0; c < C; ++c) {
      const ErrorMeasures e = MeasureErrors(pred.col(c), truth.col(data_col[c]));
      if (!std::isfinite(e.rms) || !std::isfinite(e.nrmse) || !std::isfinite(e.rel_rms) || !std::isfinite(e.max_rel))
        throw hsh::Error(o.input + ": the errors of channel '" + model.channels[c] +
                         "' are not finite (values or predictions too large for double arithmetic)");
      j["channels"][model.channels[c]] = {{"n_samples", e.n}, {"rms", e.rms}, {"nrmse", e.nrmse},
                                          {"rel_rms", e.rel_rms}, {"max_rel", e.max_rel}};
      if (se.size()) j["channels"][model.channels[c]]["mean_standard_error"] = se.col(c).mean();
      double coverage = -1;
      if (lo.size()) {
        // Fraction of the measured values inside the interval (CONVENTIONS 5).
        const Eigen::VectorXd y = truth.col(data_col[c]);
        coverage = double(((y.array() >= lo.col(c).array()) && (y.array() <= hi.col(c).array())).count()) /
                   double(y.size());
        j["channels"][model.channels[c]]["coverage"] = coverage;
        mean_coverage += coverage / C;
      }
      mean.rms += e.rms / C;
      mean.nrmse += e.nrmse / C;
      mean.rel_rms += e.rel_rms / C;
      mean.max_rel = std::max(mean.max_rel, e.max_rel);
      h << "  " << model.channels[c] << ": rms " << e.rms << ", nrmse " << e.nrmse << ", rel_rms " << e.rel_rms
        << ", max_rel " << e.max_rel;
      if (se.size()) h << ", mean prediction s.e. " << se.col(c).mean();
      if (lo.size()) h << ", " << 100 * o.level << " % interval covers " << 100 * coverage << " %";
      h << "\n";
    }
    j["rms"] = mean.rms;
    j["nrmse"] = mean.nrmse;
    j["rel_rms"] = mean.rel_rms;
    j["max_rel"] = mean.max_rel;
    if (lo.size()) j["coverage"] = mean_coverage;
  }

  if (!o.output.empty()) {
    if (EndsWith(o.output, ".h5") || EndsWith(o.output, ".hdf5")) {
      Measurements out;
      out.x = data.x;
      out.value = pred;
      out.channels = model.channels;
      if (se.size() && (se.array() > 0).all()) out.sigma = se;
      out.source = "hshfit eval of " + o.model;
      std::vector<ExtraSampleDataset> extra;
      if (lo.size()) {
        extra.push_back({"lo", lo, {{"level", o.level}}});
        extra.push_back({"hi", hi, {{"level", o.level}}});
      }
      WriteMeasurements(o.output, out, extra);
    } else {
      std::vector<std::string> header = {"theta_i", "phi_i", "theta_o", "phi_o"};
      const Eigen::Index S = data.size();
      const int per = 1 + (se.size() ? 1 : 0) + (lo.size() ? 2 : 0) + (on_grid ? 0 : 1);
      Eigen::MatrixXd table(S, 4 + per * C);
      table.col(0) = data.x.theta_i;
      table.col(1) = data.x.phi_i;
      table.col(2) = data.x.theta_o;
      table.col(3) = data.x.phi_o;
      int col = 4;
      for (int c = 0; c < C; ++c) {
        header.push_back(model.channels[c] + "_pred");
        table.col(col++) = pred.col(c);
        if (se.size()) {
          header.push_back(model.channels[c] + "_se");
          table.col(col++) = se.col(c);
        }
        if (lo.size()) {
          header.push_back(model.channels[c] + "_lo");
          table.col(col++) = lo.col(c);
          header.push_back(model.channels[c] + "_hi");
          table.col(col++) = hi.col(c);
        }
        if (!on_grid) {
          header.push_back(model.channels[c] + "_measured");
          table.col(col++) = truth.col(data_col[c]);
        }
      }
      WriteCsvTable(o.output, header, table);
    }
    j["output"] = o.output;
    h << "  predictions -> " << o.output << "\n";
  }
  Emit(o.json, j, h.str());
  return 0;
}

}  // namespace

void RegisterEval(CLI::App& app, Runner* run) {
  auto o = std::make_shared<EvalOptions>();
  auto* sub = app.add_subcommand("eval", "evaluate a model at measurements (errors) or on a grid");
  sub->add_option("model", o->model, "model file (HDF5)")->required();
  sub->add_option("input", o->input, "measurement file to evaluate at");
  sub->add_option("-o,--output", o->output, "predictions: .csv or .h5");
  AddImportFlags(sub, &o->import);
  sub->add_option("--grid", o->grid, "evaluate on an N-per-angle grid instead of samples")->check(CLI::Range(1, 1000));
  sub->add_option("--channel", o->channel, "evaluate only this channel");
  sub->add_option("--texel", o->texel,
                  "texel T: the model of texel T of a texel-models file, at texel T's samples of a texel set "
                  "(docs/TEXELS.md)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--max-theta-deg", o->max_theta_deg, "use only samples with theta_i, theta_o <= this (degrees)")
      ->check(CLI::Range(0.0, 90.0));
  sub->add_option("--level", o->level,
                  "level of the prediction interval <ch>_lo, <ch>_hi (a new measurement at x; docs/INTERVALS.md)")
      ->capture_default_str()
      ->check(FiniteBetween(0.0, 1.0));
  AddJsonFlag(sub, &o->json);
  sub->callback([o, run] { *run = [o] { return RunEval(*o); }; });
}

}  // namespace hshfit::cli
