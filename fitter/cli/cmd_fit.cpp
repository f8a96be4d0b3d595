// hshfit fit MEASUREMENTS.h5 -o MODEL.h5 [--basis F] [--order N] [--solver S]
//   [--lambda L | --lambda-rule gcv|cv] [--regulariser ridge|smoothness]
//   [--folds K] [--fold-kind random|incidence] [--target brdf|brdf-coscos|brdf-coscos-soft]
//   [--loss none|huber|cauchy] [--loss-scale X] [--rcond R] [--no-sigma]
//   [--theta-h-warp G] [--theta-d-order P] [--phi-d-order Q] [--link identity|log]
//   [--channel NAME] [--seed S] [--no-checks] [--no-complement] [--no-covariance]
//   [--quiet] [--json]
//   [--auto [--families F,...] [--max-order N] [--max-coefficients K] [--score-max-theta-deg T] [--no-prune]
//           [--warps G,...] [--degree-caps none|P:Q,...] [--links identity[,log]] [--log-link-candidates N]]
// CONVENTIONS 7: JSON keys basis, order, n_coefficients, lambda, solver,
// train.{rms,nrmse,rel_rms}, time_s (mean over channels) and per channel.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "cli.h"
#include "cli_data.h"
#include "hsh/error.h"
#include "hsh/basis.h"
#include "hshfit/coefficient_pruning.h"
#include "hshfit/fit.h"
#include "hshfit/memory_budget.h"
#include "hshfit/model_file.h"
#include "hshfit/model_selection.h"
#include "hshfit/report_json.h"
#include "progress_bar.h"
#include "validators.h"

namespace hshfit::cli {
namespace {

// The flags' values; every default is the library's (FitOptions,
// AutoOptions, PruningOptions), shown as such by --help.
struct FitCliOptions {
  FitCliOptions() {
    const FitOptions f;
    basis = hsh::ToString(f.family);
    order = f.order;
    target = ToString(f.target);
    solver = ToString(f.solver.solver);
    loss = ToString(f.solver.loss);
    loss_scale = f.solver.loss_scale;
    rcond = f.solver.rcond;
    regulariser = ToString(f.regulariser);
    lambda_rule = ToString(f.lambda_rule);
    lambda = f.lambda;
    folds = f.folds;
    fold_kind = ToString(f.fold_kind);
    seed = f.seed;
    theta_h_warp = f.theta_h_warp;
    link = ToString(f.link);
    max_albedo = f.max_albedo;
    const AutoOptions a;
    max_order = a.max_order;
    max_coefficients = a.max_coefficients;
    score_max_theta_deg = a.score_max_theta * 180 / hsh::kPi;
    prune_tolerance_se = a.pruning.tolerance_se;
    warps = a.theta_h_warps;
    for (const hsh::DegreeCaps& c : a.halfdiff_caps)
      degree_caps.push_back(c.any() ? std::to_string(c.theta_d) + ":" + std::to_string(c.phi_d) : "none");
    for (Link l : a.links) links.push_back(ToString(l));
    log_link_candidates = a.log_link_candidates;
  }
  std::string input, output, basis, solver, lambda_rule, regulariser, fold_kind, target, loss, link, channel;
  ImportFlags import;
  int order = 0, folds = 0, theta_d_order = -1, phi_d_order = -1;
  double lambda = 0, loss_scale = 0, rcond = 0, theta_h_warp = 0, max_albedo = 0;
  std::uint64_t seed = 0;
  bool no_sigma = false, no_checks = false, no_prune = false, no_complement = false, no_covariance = false,
       quiet = false, json = false, validate = false, autoselect = false, plausible = false, no_plausible = false,
       held_out_noise = false;
  std::vector<std::string> families, links, degree_caps;
  std::vector<double> warps;
  int max_order = 0, max_coefficients = 0, log_link_candidates = 0;
  double score_max_theta_deg = 0, prune_tolerance_se = 0;
};

// "none" or "P:Q" (each -1 or >= 0) of --degree-caps; a usage error otherwise.
hsh::DegreeCaps DegreeCapsFromString(const std::string& text) {
  if (text == "none") return {};
  hsh::DegreeCaps c;
  char colon = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> c.theta_d >> colon >> c.phi_d) || colon != ':' || (in >> extra) || c.theta_d < -1 || c.phi_d < -1)
    throw CLI::ValidationError("--degree-caps", "'" + text + "' is not none or P:Q (theta_d order P, phi_d order Q, "
                                                "each -1 = none or >= 0)");
  return c;
}

FitOptions ToFitOptions(const FitCliOptions& o) {
  FitOptions f;
  f.family = hsh::FamilyFromString(o.basis);
  f.order = o.order;
  f.target = TargetFromString(o.target);
  f.theta_h_warp = o.theta_h_warp;
  f.caps = {o.theta_d_order, o.phi_d_order};
  f.link = LinkFromString(o.link);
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
  f.held_out_noise = o.held_out_noise;
  f.plausible = o.plausible;
  f.max_albedo = o.max_albedo;
  // Options that do not go together (e.g. --loss huber with --solver qr) are usage errors.
  if (const std::string why = f.Invalid(); !why.empty()) throw CLI::ValidationError(why);
  return f;
}

AutoOptions ToAutoOptions(const FitCliOptions& o) {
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
  a.plausible = !o.no_plausible;
  a.theta_h_warps = o.warps;
  a.halfdiff_caps.clear();
  for (const auto& text : o.degree_caps) a.halfdiff_caps.push_back(DegreeCapsFromString(text));
  a.links.clear();
  for (const auto& name : o.links) a.links.push_back(LinkFromString(name));
  a.log_link_candidates = o.log_link_candidates;
  if (const std::string why = a.Invalid(); !why.empty()) throw CLI::ValidationError("--auto", why);
  return a;
}

// Bytes a fit needs at least (memory_budget.h): the P x P normal matrix or
// covariance, (P + Pc)^2 with the complement check, and the design rows held
// at once (a streaming solver holds at most kStreamingDoubles of them).
void CheckFitMemory(const std::string& input, const Measurements& data, const FitOptions& f) {
  constexpr double kStreamingDoubles = 2e8;  // fit.h: qr streams as tsqr above this
  const double p = hsh::BasisSize(f.family, f.order);
  const double pc = f.nonreciprocal_check ? hsh::BasisSize(f.family, f.order, hsh::Part::kComplement) : 0;
  const double s = static_cast<double>(data.size());
  const double bytes = 8 * ((p + pc) * (p + pc) + std::min(s * (p + pc), kStreamingDoubles));
  CheckMemory(input, "fitting " + hsh::ToString(f.family) + " order " + std::to_string(f.order) + " (" +
                         std::to_string(static_cast<long long>(p)) + " coefficients" +
                         (pc > 0 ? " + " + std::to_string(static_cast<long long>(pc)) + " complement" : "") +
                         ", " + std::to_string(data.size()) + " samples)",
              bytes);
}

// Fit(), with a data error from the library named by the input file (e.g.
// "1 samples for 10 coefficients" -> "in.h5: 1 samples ...").
FitReport FitNamingInput(const Measurements& data, const FitOptions& f, const std::string& input,
                         const AutoReport* selection = nullptr) {
  try {
    return selection ? FitChosen(data, *selection, f) : Fit(data, f);
  } catch (const hsh::PreconditionError&) {
    throw;
  } catch (const hsh::Error& e) {
    const std::string what = e.what();
    if (what.rfind(input, 0) == 0) throw;
    throw hsh::Error(input + ": " + what);
  }
}

// Nothing non-finite is written with exit status 0: values whose squares
// overflow (|f| near 1e300) give finite coefficients but inf/NaN errors.
void CheckFiniteResults(const FitReport& r, const std::string& input) {
  if (!r.model.coefficients.allFinite())
    throw hsh::Error(input + ": the fitted coefficients are not finite (values too large for double arithmetic?)");
  for (const auto& ch : r.channels)
    if (!std::isfinite(ch.train.rms) || !std::isfinite(ch.train.nrmse) || !std::isfinite(ch.train.rel_rms))
      throw hsh::Error(input + ": channel '" + ch.name + "': the training errors are not finite (rms " +
                       std::to_string(ch.train.rms) + "): values too large for double arithmetic (rescale them)");
}

int RunFit(const FitCliOptions& o) {
  if (o.output.empty()) throw CLI::RequiredError("-o MODEL.h5");
  RefuseOverwritingInput(o.output, {o.input});
  // Usage errors (exit 2): --auto chooses the warp and the link itself
  // (restricted by --warps and --links), and only the half/difference
  // families have a theta_h; --no-plausible is --auto's.
  if (o.no_plausible && !o.autoselect)
    throw CLI::ValidationError("--no-plausible", "only with --auto (a fit without --plausible is unconstrained)");
  if (o.plausible && o.no_plausible) throw CLI::ValidationError("--plausible", "excludes --no-plausible");
  if (o.autoselect && (o.theta_h_warp != 1.0 || o.link != "identity"))
    throw CLI::ValidationError("--auto", "chooses the warp and the link: restrict them with --warps and --links, "
                                         "not --theta-h-warp or --link");
  if (o.autoselect && (o.theta_d_order != -1 || o.phi_d_order != -1))
    throw CLI::ValidationError("--auto", "chooses the degree caps: restrict them with --degree-caps, "
                                         "not --theta-d-order or --phi-d-order");
  if (const std::string why = DegreeCapsProblem(hsh::FamilyFromString(o.basis), o.order, {o.theta_d_order, o.phi_d_order});
      !why.empty())
    throw CLI::ValidationError("--theta-d-order/--phi-d-order", why);
  if (const std::string why = ThetaHWarpProblem(hsh::FamilyFromString(o.basis), o.theta_h_warp); !why.empty())
    throw CLI::ValidationError("--theta-h-warp", why);
  FitOptions f = ToFitOptions(o);
  Measurements data = LoadMeasurements(o.input, o.import);
  if (!o.channel.empty()) data = SelectChannel(data, o.channel, o.input);
  ProgressBar bar(o.quiet || o.json);
  f.progress = [&bar](const std::string& stage, double x) { bar.Update(stage, x); };
  AutoReport selection;
  if (o.autoselect) {
    bar.Update("model selection", 0.0);
    selection = SelectModel(data, ToAutoOptions(o));
    bar.Update("model selection", 1.0);
  }
  if (!o.autoselect) CheckFitMemory(o.input, data, f);
  // --auto: FitChosen fits ChosenFitOptions(selection, f), reusing the selection's constrained work.
  FitReport r = FitNamingInput(data, f, o.input, o.autoselect ? &selection : nullptr);
  bar.Clear();
  CheckFiniteResults(r, o.input);

  Model& m = r.model;
  m.strings["software_version"] = "hshfit " HSHFIT_VERSION;
  m.strings["command_line"] = CommandLine();
  m.strings["input_file"] = o.input;
  m.strings["input_sha256"] = Sha256File(o.input);
  if (o.autoselect) m.strings["auto_choice"] = AutoChoiceText(selection);
  WriteModel(o.output, m);

  nlohmann::json j = FitReportJson(r);
  if (o.autoselect) j["auto"] = AutoReportJson(selection);
  j["output"] = o.output;
  const std::string text = (o.autoselect ? selection.FullReport() : "") + r.FullReport() + " -> " + o.output + "\n";
  Emit(o.json, j, text);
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
  AddImportFlags(sub, &o->import);
  sub->add_option("--basis", o->basis, "basis family")->capture_default_str()->check(NameOf(hsh::FamilyFromString));
  sub->add_option("--order", o->order, "basis order N")->capture_default_str()->check(CLI::Range(0, hsh::kMaxOrder));
  sub->add_option("--solver", o->solver, "least-squares solver")->capture_default_str()->check(NameOf(SolverFromString));
  sub->add_option("--lambda", o->lambda, "Tikhonov weight (0 = none) with --lambda-rule fixed")
      ->capture_default_str()
      ->check(FiniteIn(0, 1e300));
  sub->add_option("--lambda-rule", o->lambda_rule, "fixed, gcv or cv")->capture_default_str()->check(NameOf(LambdaRuleFromString));
  sub->add_option("--regulariser", o->regulariser, "ridge or smoothness")->capture_default_str()->check(NameOf(RegulariserFromString));
  sub->add_option("--folds", o->folds, "cross-validation folds")->capture_default_str()->check(CLI::Range(2, 1000000));
  sub->add_option("--fold-kind", o->fold_kind, "random or incidence (group folds by incidence direction)")
      ->capture_default_str()
      ->check(NameOf(FoldKindFromString));
  sub->add_option("--target", o->target, "fitted quantity: brdf, brdf-coscos or brdf-coscos-soft (f sqrt(cos^2 + 0.02^2) per direction: brdf-coscos with a finite f at the horizon)")->capture_default_str()->check(NameOf(TargetFromString));
  sub->add_option("--loss", o->loss, "robust loss for Ceres solvers: none, huber, cauchy")
      ->capture_default_str()
      ->check(NameOf(LossFromString));
  sub->add_option("--loss-scale", o->loss_scale, "robust loss scale (0: 1.4826 MAD of LS residuals)")
      ->check(FiniteIn(0, 1e300));
  sub->add_option("--rcond", o->rcond, "relative singular value threshold of rank-revealing solvers")
      ->capture_default_str()
      ->check(FiniteAbove(0, 1));
  sub->add_option("--theta-h-warp", o->theta_h_warp,
                  "halfdiff-hsh(-aniso): theta_h enters the basis as (pi/2) (theta_h / (pi/2))^G, 0 < G <= 1 "
                  "(1: unwarped; 0.5: MERL's theta_h spacing, for sharp specular lobes)")
      ->capture_default_str();
  sub->add_option("--theta-d-order", o->theta_d_order,
                  "halfdiff-hsh(-aniso): keep only functions of degree <= P in theta_d (-1: the order); with a high "
                  "--order for theta_h, for sharp lobes")
      ->capture_default_str();
  sub->add_option("--phi-d-order", o->phi_d_order,
                  "halfdiff-hsh(-aniso): keep only harmonics |q| <= Q of phi_d (-1: no cap)")
      ->capture_default_str();
  sub->add_option("--link", o->link,
                  "identity (target = B c) or log (target = exp(B c): positive, fitted by Levenberg-Marquardt "
                  "from the linear fit of log target)")
      ->capture_default_str()
      ->check(NameOf(LinkFromString));
  sub->add_option("--channel", o->channel, "fit only this channel");
  sub->add_option("--seed", o->seed, "seed for random folds")->capture_default_str()->check(Unsigned());
  sub->add_flag("--no-sigma", o->no_sigma, "ignore /samples/sigma (unweighted fit)");
  sub->add_flag("--no-checks", o->no_checks, "skip the physical checks");
  sub->add_flag("--no-complement", o->no_complement,
                "skip the non-reciprocal energy check (a joint fit with the complement basis, its order bounded "
                "so that its sums cost at most ~0.27 of the fit's Gram: docs/FITTER.md)");
  sub->add_flag("--no-covariance", o->no_covariance, "do not store the coefficient covariance in the model file");
  sub->add_flag("--held-out-noise", o->held_out_noise,
                "prediction intervals' noise model from cross-validated residuals, with a model-error factor "
                "(K refits, about two more passes over the samples; always on with --auto): docs/INTERVALS.md");
  sub->add_flag("--plausible", o->plausible,
                "fit under f >= 0 on a dense set of direction pairs (grazing included) and albedo <= --max-albedo "
                "(the default of --auto)");
  sub->add_flag("--no-plausible", o->no_plausible, "--auto: fit without the plausibility constraints");
  sub->add_option("--max-albedo", o->max_albedo,
                  "largest directional albedo a plausible fit allows (--auto: at least the data's own level)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_flag("--validate", o->validate, "report held-out errors over --folds / --fold-kind folds");
  sub->add_flag("--auto", o->autoselect,
                "choose family, fitted quantity, order and lambda by cross-validation (one-SE rule), test for "
                "anisotropy, check stability and prune coefficients (model_selection.h)");
  sub->add_flag("--no-prune", o->no_prune, "--auto: keep every function of the chosen order (no coefficient pruning)");
  sub->add_option("--prune-tolerance-se", o->prune_tolerance_se,
                  "--auto: pruning may raise the CV error by this many standard errors")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  sub->add_option("--families", o->families, "--auto: families to consider (default: all)")
      ->delimiter(',')
      ->check(NameOf(hsh::FamilyFromString));
  sub->add_option("--max-order", o->max_order, "--auto: largest order")->capture_default_str()->check(CLI::Range(0, hsh::kMaxOrder));
  sub->add_option("--max-coefficients", o->max_coefficients, "--auto: largest model size")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000000));
  sub->add_option("--score-max-theta-deg", o->score_max_theta_deg,
                  "--auto: score held-out samples with theta_i, theta_o <= this (degrees)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 90.0));
  sub->add_option("--warps", o->warps,
                  "--auto: theta_h warp exponents scored for the half/difference families (each in (0, 1])")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 1.0));
  sub->add_option("--degree-caps", o->degree_caps,
                  "--auto: degree caps scored for the half/difference families: none or P:Q (theta_d order P, "
                  "phi_d order Q; -1 = no cap)")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("--links", o->links, "--auto: links to score (identity must be among them; log: Levenberg-Marquardt "
                                       "for the --log-link-candidates best candidates)")
      ->delimiter(',')
      ->capture_default_str()
      ->check(NameOf(LinkFromString));
  sub->add_option("--log-link-candidates", o->log_link_candidates,
                  "--auto: how many of the best identity candidates are also scored with the log link")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  sub->add_flag("-q,--quiet", o->quiet, "no progress bar or warnings");
  AddJsonFlag(sub, &o->json);
  sub->callback([o, run] { *run = [o] { return RunFit(*o); }; });
}

}  // namespace hshfit::cli
