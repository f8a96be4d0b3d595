// hshfit fit MEASUREMENTS.h5 -o MODEL.h5 [--basis F] [--order N] [--solver S]
//   [--lambda L | --lambda-rule gcv|cv] [--regulariser ridge|smoothness]
//   [--folds K] [--fold-kind random|incidence] [--target brdf|brdf-coscos]
//   [--loss none|huber|cauchy] [--loss-scale X] [--rcond R] [--no-sigma]
//   [--channel NAME] [--seed S] [--no-checks] [--no-complement] [--no-covariance]
//   [--quiet] [--json]
//   [--auto [--families F,...] [--max-order N] [--max-coefficients K] [--score-max-theta-deg T] [--no-prune]]
// CONVENTIONS 7: JSON keys basis, order, n_coefficients, lambda, solver,
// train.{rms,nrmse,rel_rms}, time_s (mean over channels) and per channel.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "cli.h"
#include "cli_data.h"
#include "fit_report_json.h"
#include "hsh/error.h"
#include "hshfit/coefficient_pruning.h"
#include "hshfit/fit.h"
#include "hshfit/model_file.h"
#include "hshfit/model_selection.h"
#include "hshfit/selected_fit.h"
#include "progress_bar.h"

namespace hshfit::cli {
namespace {

struct FitCliOptions {
  std::string input, output, basis = "isotropic-hsh", solver = "qr", lambda_rule = "fixed",
                             regulariser = "ridge", fold_kind = "random", target = "brdf", loss = "none",
                             channel, format = "auto";
  int order = 4, folds = 5;
  double lambda = 0, loss_scale = 0, rcond = 1e-12;
  std::uint64_t seed = 1;
  bool no_sigma = false, no_checks = false, no_prune = false, no_complement = false, no_covariance = false, quiet = false, json = false, validate = false, autoselect = false;
  std::vector<std::string> families;
  int max_order = 16, max_coefficients = 600;
  double score_max_theta_deg = 85, prune_tolerance_se = 0;
};

// The --auto part of the report (model_selection.h lists the JSON keys).
void AutoJson(const AutoReport& ar, nlohmann::json* jout, std::ostringstream* hout) {
  nlohmann::json& jauto = *jout;
  std::ostringstream& hauto = *hout;
  auto cand = [](const Candidate& c) {
    return nlohmann::json{{"basis", hsh::ToString(c.family)}, {"target", ToString(c.target)}, {"order", c.order},
                          {"n_coefficients", c.n_coefficients}, {"lambda", c.lambda}, {"cv_rel_rms", c.score},
                          {"cv_rel_rms_se", c.score_se}};
  };
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  jauto["chosen"] = cand(ar.chosen);
  jauto["chosen"]["n_kept"] = ar.pruning.n_after;
  jauto["best"] = cand(ar.best);
  jauto["rule"] = ar.rule;
  jauto["folds"] = {{"kind", ToString(ar.fold_kind)}, {"n", ar.n_folds}, {"reason", ar.fold_reason}};
  jauto["time_s"] = ar.time_s;
  for (const auto& c : ar.candidates) jauto["candidates"].push_back(cand(c));
  jauto["n_scored"] = ar.n_scored;
  const AnisotropyTest& t = ar.anisotropy;
  jauto["anisotropy"] = {{"tested", ar.anisotropy_tested}};
  if (ar.anisotropy_tested) {
    jauto["anisotropy"].update({{"order", t.order}, {"anisotropy_l2", t.anisotropy_l2}, {"cv_gain", t.cv_gain}, {"cv_z", num(t.cv_z)}, {"cv_p_value", num(t.cv_p_value)},
                                {"f_statistic", num(t.f_statistic)},
                                {"p_value", num(t.p_value)}, {"df1", t.df1}, {"df2", t.df2},
                                {"azimuth_spread_deg", t.azimuth_spread * 180 / hsh::kPi}, {"determined", t.determined},
                                {"anisotropic", t.anisotropic}, {"reason", t.reason}});
  } else {
    jauto["anisotropy"]["reason"] = ar.anisotropy_note;
  }
  if (!ar.anisotropy_note.empty()) jauto["anisotropy"]["note"] = ar.anisotropy_note;
  jauto["rejected"] = nlohmann::json::array();
  for (const auto& rj : ar.rejected) jauto["rejected"].push_back({{"basis", hsh::ToString(rj.family)}, {"reason", rj.reason}});
  const Stability& st = ar.stability;
  if (st.checked)
    jauto["stability"] = {{"supported", st.supported}, {"zero_score", st.zero_score}, {"verdict", st.verdict},
                          {"physics_pass", st.physics_pass}, {"min_value", st.physics.min_value},
                          {"albedo_max", st.physics.albedo_max}, {"fallback", st.fallback}};
  const Pruning& p = ar.pruning;
  jauto["pruning"] = {{"ran", ar.pruned}, {"n_before", p.n_before}, {"n_after", p.n_after},
                      {"n_dropped", p.n_before - p.n_after}, {"cv_rel_rms_before", p.score_before},
                      {"cv_rel_rms_se_before", p.score_se_before}, {"cv_rel_rms_after", p.score_after},
                      {"cv_rel_rms_se_after", p.score_se_after}};
  jauto["pruning"]["path"] = nlohmann::json::array();
  for (const auto& s : p.path)
    jauto["pruning"]["path"].push_back({{"n_coefficients", s.n_coefficients}, {"cv_rel_rms", s.score}, {"cv_rel_rms_se", s.score_se}});
  if (ar.best.score > 0.25) {
    const std::string w = "no candidate predicts held-out " +
                          std::string(ar.fold_kind == FoldKind::kIncidence ? "incidences" : "samples") +
                          " to better than " + std::to_string(int(100 * ar.best.score + 0.5)) +
                          " % rel_rms: the data cannot support a model that is trustworthy away from the measured samples";
    jauto["warning"] = w;
    hauto << "  warning: " << w << "\n";
  }
  hauto.precision(4);
  hauto << "model selection (" << ar.candidates.size() << " candidates, " << ar.time_s << " s): "
        << ar.fold_reason << "\n";
  hauto << "  anisotropy: " << (ar.anisotropy_tested ? t.reason : ar.anisotropy_note);
  if (ar.anisotropy_tested && !ar.anisotropy_note.empty()) hauto << " (" << ar.anisotropy_note << ")";
  hauto << "\n";
  for (const auto& rj : ar.rejected) hauto << "  rejected " << hsh::ToString(rj.family) << ": " << rj.reason << "\n";
  hauto << "  chosen by the " << ar.rule << " rule" << (st.fallback ? " and the stability checks" : "") << ": "
        << hsh::ToString(ar.chosen.family) << " order " << ar.chosen.order << " (" << ar.chosen.n_coefficients
        << " coefficients, target " << ToString(ar.chosen.target) << ", lambda " << ar.chosen.lambda << "), CV rel_rms "
        << ar.chosen.score << " +- " << ar.chosen.score_se << "\n";
  if (st.checked) {
    hauto << "  stability: " << (st.supported ? "supported" : "not supported") << " (f = 0 scores " << st.zero_score
          << "), physical checks of the choice " << (st.physics_pass ? "pass" : "fail") << " (min f "
          << st.physics.min_value << ", albedo max " << st.physics.albedo_max << ")\n";
    if (!st.verdict.empty()) hauto << "  verdict: " << st.verdict << "\n";
  }
  if (ar.pruned)
    hauto << "  pruning: kept " << p.n_after << " of " << p.n_before << " functions (dropped " << p.n_before - p.n_after
          << "), CV rel_rms " << p.score_before << " +- " << p.score_se_before << " -> " << p.score_after << " +- "
          << p.score_se_after << "\n";
  hauto << "  runner-ups:\n";
  for (size_t k = 0; k < ar.candidates.size() && k < 8; ++k) {
    const auto& c = ar.candidates[k];
    hauto << "    " << hsh::ToString(c.family) << " order " << c.order << " " << ToString(c.target) << ": "
          << c.n_coefficients << " coefficients, CV rel_rms " << c.score << " +- " << c.score_se << "\n";
  }
}

int RunFit(const FitCliOptions& o) {
  if (o.output.empty()) throw CLI::RequiredError("-o MODEL.h5");
  if (o.output == o.input) throw hsh::Error(o.output + ": refusing to overwrite the input file");
  FitOptions f;
  f.family = hsh::FamilyFromString(o.basis);
  f.order = o.order;
  f.target = TargetFromString(o.target);
  f.solver.solver = SolverFromString(o.solver);
  f.solver.loss = LossFromString(o.loss);
  f.solver.loss_scale = o.loss_scale;
  f.solver.rcond = o.rcond;
  f.regulariser = RegulariserFromString(o.regulariser);
  f.lambda_rule = LambdaRuleFromString(o.lambda_rule);
  f.lambda = o.lambda;
  f.folds = o.folds;
  f.fold_kind = FoldKindFromString(o.fold_kind);
  f.seed = o.seed;
  f.use_sigma = !o.no_sigma;
  f.physical_checks = !o.no_checks;
  f.nonreciprocal_check = !o.no_complement;
  f.covariance = !o.no_covariance;
  f.validate = o.validate;
  if (const std::string why = f.Invalid(); !why.empty()) throw hsh::Error(why);

  Measurements data = LoadMeasurements(o.input, o.format);
  if (!o.channel.empty()) data = data.Channel(data.ChannelIndex(o.channel));
  ProgressBar bar(o.quiet || o.json);
  f.progress = [&bar](const std::string& stage, double x) { bar.Update(stage, x); };
  nlohmann::json jauto;
  std::ostringstream hauto;
  AutoReport ar;
  if (o.autoselect) {
    AutoOptions a;
    for (const auto& name : o.families) a.families.push_back(hsh::FamilyFromString(name));
    a.max_order = o.max_order;
    a.max_coefficients = o.max_coefficients;
    a.score_max_theta = o.score_max_theta_deg * hsh::kPi / 180;
    a.seed = o.seed;
    a.use_sigma = !o.no_sigma;
    a.prune = !o.no_prune;
    a.pruning.tolerance_se = o.prune_tolerance_se;
    a.check_stability = !o.no_checks;
    bar.Update("model selection", 0.0);
    ar = SelectModel(data, a);
    bar.Update("model selection", 1.0);
    ApplySelection(ar, &f);
    AutoJson(ar, &jauto, &hauto);
  }
  FitReport r = Fit(data, f);
  bar.Clear();

  Model& m = r.model;
  m.strings["software_version"] = "hshfit " HSHFIT_VERSION;
  m.strings["command_line"] = CommandLine();
  m.strings["input_file"] = o.input;
  m.strings["input_sha256"] = Sha256File(o.input);
  WriteModel(o.output, m);

  nlohmann::json j = FitReportJson(r, f, m);
  if (o.autoselect) j["auto"] = jauto;
  j["output"] = o.output;

  std::ostringstream h;
  h.precision(4);
  h << hauto.str();
  h << hsh::ToString(f.family) << " order " << f.order << ": " << m.n_coefficients() << " coefficients x "
    << r.channels.size() << " channel(s) from " << r.n_samples << " samples, solver " << ToString(f.solver.solver)
    << ", lambda " << r.lambda << " (" << r.lambda_rule << ", " << ToString(f.regulariser) << ")\n";
  h << "  condition " << r.condition << ", rank " << r.rank << " of " << m.n_coefficients() << ", dof " << r.dof
    << "\n";
  for (size_t c = 0; c < r.validation.size(); ++c)
    h << "  " << r.channels[c].name << ": held-out (" << r.validation_folds << ") rms " << r.validation[c].rms
      << ", nrmse " << r.validation[c].nrmse << ", rel_rms " << r.validation[c].rel_rms << "\n";
  for (const auto& ch : r.channels)
    h << "  " << ch.name << ": train rms " << ch.train.rms << ", nrmse " << ch.train.nrmse << ", rel_rms "
      << ch.train.rel_rms << ", max_rel " << ch.train.max_rel << "\n";
  h << "  residual energy " << 100 * r.residual_energy_fraction << " %";
  if (r.nonreciprocal_energy_fraction >= 0)
    h << ", of which non-reciprocal (removed by the projection) " << 100 * r.nonreciprocal_energy_fraction << " %";
  h << "\n";
  if (r.physics_checked)
    h << "  checks: min f " << r.physics.min_value << ", albedo max " << r.physics.albedo_max << ", "
      << 100 * r.physics.far_fraction << " % of the domain farther than " << r.physics.far_angle
      << " deg from any sample (max |f| there " << r.physics.far_max_ratio << " x data max)\n";
  h << "  time " << r.time_total_s << " s -> " << o.output << "\n";
  Emit(o.json, j, h.str());
  if (!o.quiet)
    for (const auto& w : r.warnings) std::fprintf(stderr, "hshfit: warning: %s\n", w.c_str());
  return 0;
}

}  // namespace

void RegisterFit(CLI::App& app, Runner* run) {
  auto o = std::make_shared<FitCliOptions>();
  auto* sub = app.add_subcommand("fit", "fit a reciprocal basis to a measurement file");
  sub->add_option("input", o->input, "measurement file (HDF5, or any importable format)")->required();
  sub->add_option("-o,--output", o->output, "model file to write (HDF5)")->required();
  sub->add_option("--format", o->format, "input format (auto, hdf5, csv, ptfe, alta, merl)")->capture_default_str();
  sub->add_option("--basis", o->basis, "basis family")->capture_default_str();
  sub->add_option("--order", o->order, "basis order N")->capture_default_str()->check(CLI::Range(0, hsh::kMaxOrder));
  sub->add_option("--solver", o->solver, "least-squares solver")->capture_default_str();
  sub->add_option("--lambda", o->lambda, "Tikhonov weight (0 = none) with --lambda-rule fixed")->capture_default_str();
  sub->add_option("--lambda-rule", o->lambda_rule, "fixed, gcv or cv")->capture_default_str();
  sub->add_option("--regulariser", o->regulariser, "ridge or smoothness")->capture_default_str();
  sub->add_option("--folds", o->folds, "cross-validation folds")->capture_default_str();
  sub->add_option("--fold-kind", o->fold_kind, "random or incidence (group folds by incidence direction)")->capture_default_str();
  sub->add_option("--target", o->target, "fitted quantity: brdf or brdf-coscos")->capture_default_str();
  sub->add_option("--loss", o->loss, "robust loss for Ceres solvers: none, huber, cauchy")->capture_default_str();
  sub->add_option("--loss-scale", o->loss_scale, "robust loss scale (0: 1.4826 MAD of LS residuals)");
  sub->add_option("--rcond", o->rcond, "relative singular value threshold of rank-revealing solvers")->capture_default_str();
  sub->add_option("--channel", o->channel, "fit only this channel");
  sub->add_option("--seed", o->seed, "seed for random folds")->capture_default_str();
  sub->add_flag("--no-sigma", o->no_sigma, "ignore /samples/sigma (unweighted fit)");
  sub->add_flag("--no-checks", o->no_checks, "skip the physical checks");
  sub->add_flag("--no-complement", o->no_complement,
                "skip the non-reciprocal energy check (a joint fit with the complement basis: its Gram costs "
                "(P + Pc)^2 / P^2, about 3x the fit's at isotropic order 12)");
  sub->add_flag("--no-covariance", o->no_covariance, "do not store the coefficient covariance in the model file");
  sub->add_flag("--validate", o->validate, "report held-out errors over --folds / --fold-kind folds");
  sub->add_flag("--auto", o->autoselect,
                "choose family, fitted quantity, order and lambda by cross-validation (one-SE rule), test for "
                "anisotropy, check stability and prune coefficients (model_selection.h)");
  sub->add_flag("--no-prune", o->no_prune, "--auto: keep every function of the chosen order (no coefficient pruning)");
  sub->add_option("--prune-tolerance-se", o->prune_tolerance_se,
                  "--auto: pruning may raise the CV error by this many standard errors")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  sub->add_option("--families", o->families, "--auto: families to consider (default: all)")->delimiter(',');
  sub->add_option("--max-order", o->max_order, "--auto: largest order")->capture_default_str();
  sub->add_option("--max-coefficients", o->max_coefficients, "--auto: largest model size")->capture_default_str();
  sub->add_option("--score-max-theta-deg", o->score_max_theta_deg,
                  "--auto: score held-out samples with theta_i, theta_o <= this (degrees)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 90.0));
  sub->add_flag("-q,--quiet", o->quiet, "no progress bar or warnings");
  AddJsonFlag(sub, &o->json);
  sub->callback([o, run] { *run = [o] { return RunFit(*o); }; });
}

}  // namespace hshfit::cli
