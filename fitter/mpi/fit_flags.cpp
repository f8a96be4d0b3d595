#include "fit_flags.h"

#include <algorithm>
#include <sstream>

#include "hsh/error.h"
#include "hshfit/model_file.h"

namespace hshfit::mpi {

void AddFitFlags(CLI::App* sub, FitFlags* o, const std::string& default_solver) {
  o->solver = default_solver;
  sub->add_option("--basis", o->basis, "basis family")->capture_default_str();
  sub->add_option("--order", o->order, "basis order N")->capture_default_str()->check(CLI::Range(0, hsh::kMaxOrder));
  sub->add_option("--solver", o->solver, "least-squares solver")->capture_default_str();
  sub->add_option("--lambda", o->lambda, "Tikhonov weight (0 = none) with --lambda-rule fixed")->capture_default_str();
  sub->add_option("--lambda-rule", o->lambda_rule, "fixed or gcv")->capture_default_str();
  sub->add_option("--regulariser", o->regulariser, "ridge or smoothness")->capture_default_str();
  sub->add_option("--target", o->target, "fitted quantity: brdf or brdf-coscos")->capture_default_str();
  sub->add_option("--rcond", o->rcond, "relative singular value threshold of rank-revealing solvers")->capture_default_str();
  sub->add_option("--channel", o->channel, "fit only this channel");
  sub->add_option("--threads", o->threads, "worker threads per rank (HSHFIT_THREADS)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  sub->add_flag("--no-sigma", o->no_sigma, "ignore /samples/sigma (unweighted fit)");
  sub->add_flag("--no-checks", o->no_checks, "skip the physical checks");
  sub->add_flag("--no-complement", o->no_complement, "skip the non-reciprocal energy check");
  sub->add_flag("--no-covariance", o->no_covariance, "do not store the coefficient covariance");
  sub->add_flag("-q,--quiet", o->quiet, "no warnings");
  sub->add_flag("--json", o->json, "print one JSON object on stdout instead of the summary");
}

FitOptions ToFitOptions(const FitFlags& o) {
  FitOptions f;
  f.family = hsh::FamilyFromString(o.basis);
  f.order = o.order;
  f.target = TargetFromString(o.target);
  f.solver.solver = SolverFromString(o.solver);
  f.solver.rcond = o.rcond;
  f.regulariser = RegulariserFromString(o.regulariser);
  f.lambda_rule = LambdaRuleFromString(o.lambda_rule);
  f.lambda = o.lambda;
  f.use_sigma = !o.no_sigma;
  f.physical_checks = !o.no_checks;
  f.nonreciprocal_check = !o.no_complement;
  f.covariance = !o.no_covariance;
  if (const std::string why = f.Invalid(); !why.empty()) throw hsh::Error(why);
  return f;
}

namespace {
nlohmann::json ErrorsJson(const ErrorMeasures& e) {
  return {{"rms", e.rms}, {"nrmse", e.nrmse}, {"rel_rms", e.rel_rms}, {"max_rel", e.max_rel}};
}
}  // namespace

nlohmann::json ReportJson(const FitReport& r, const FitOptions& f) {
  nlohmann::json j;
  j["basis"] = hsh::ToString(f.family);
  j["order"] = f.order;
  j["n_coefficients"] = r.model.n_coefficients();
  j["n_samples"] = r.n_samples;
  j["lambda"] = r.lambda;
  j["lambda_rule"] = r.lambda_rule;
  j["regulariser"] = ToString(f.regulariser);
  j["solver"] = r.model.solver;
  j["target"] = ToString(f.target);
  j["condition"] = r.condition;
  j["rank"] = r.rank;
  if (r.solver_rank >= 0) j["solver_rank"] = r.solver_rank;
  j["dof"] = r.dof;
  j["residual_energy_fraction"] = r.residual_energy_fraction;
  if (r.nonreciprocal_energy_fraction >= 0) j["nonreciprocal_energy_fraction"] = r.nonreciprocal_energy_fraction;
  ErrorMeasures mean;
  for (const auto& ch : r.channels) {
    j["channels"][ch.name]["train"] = ErrorsJson(ch.train);
    j["channels"][ch.name]["sigma2"] = ch.sigma2;
    mean.rms += ch.train.rms / r.channels.size();
    mean.nrmse += ch.train.nrmse / r.channels.size();
    mean.rel_rms += ch.train.rel_rms / r.channels.size();
    mean.max_rel = std::max(mean.max_rel, ch.train.max_rel);
  }
  j["train"] = ErrorsJson(mean);
  if (r.physics_checked) {
    j["checks"] = {{"min_value", r.physics.min_value},
                   {"negative_fraction", r.physics.negative_fraction},
                   {"albedo_max", r.physics.albedo_max},
                   {"albedo_max_theta_i", r.physics.albedo_max_theta_i},
                   {"far_fraction", r.physics.far_fraction},
                   {"far_max_ratio", r.physics.far_max_ratio},
                   {"far_angle_deg", r.physics.far_angle}};
  }
  j["warnings"] = r.warnings;
  j["time_s"] = r.time_total_s;
  j["time_build_s"] = r.time_build_s;
  j["time_solve_s"] = r.time_solve_s;
  return j;
}

std::string ReportLine(const FitReport& r, const FitOptions& f) {
  std::ostringstream h;
  h.precision(4);
  h << hsh::ToString(f.family) << " order " << f.order << ": " << r.model.n_coefficients() << " coefficients x "
    << r.channels.size() << " channel(s) from " << r.n_samples << " samples, solver " << r.model.solver;
  for (const auto& ch : r.channels)
    h << "; " << ch.name << " train rms " << ch.train.rms << ", rel_rms " << ch.train.rel_rms;
  return h.str();
}

void AddProvenance(Model* m, const std::string& input) {
  m->strings["software_version"] = "hshfit-mpi " HSHFIT_VERSION;
  m->strings["command_line"] = CommandLine();
  m->strings["input_file"] = input;
  m->strings["input_sha256"] = Sha256File(input);
}

}  // namespace hshfit::mpi
