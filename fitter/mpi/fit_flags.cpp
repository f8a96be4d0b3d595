#include "fit_flags.h"

#include <algorithm>
#include <sstream>

#include "hsh/error.h"
#include "hshfit/model_file.h"

namespace hshfit::mpi {

FitFlags::FitFlags() {
  const FitOptions f;
  basis = hsh::ToString(f.family);
  solver = ToString(f.solver.solver);
  lambda_rule = ToString(f.lambda_rule);
  regulariser = ToString(f.regulariser);
  target = ToString(f.target);
  order = f.order;
  lambda = f.lambda;
  rcond = f.solver.rcond;
}

void AddFitFlags(CLI::App* sub, FitFlags* o, const std::string& default_solver) {
  o->solver = default_solver;
  sub->add_option("--basis", o->basis, "basis family")->capture_default_str();
  sub->add_option("--order", o->order, "basis order N")->capture_default_str()->check(CLI::Range(0, hsh::kMaxOrder));
  sub->add_option("--solver", o->solver, "least-squares solver")->capture_default_str();
  sub->add_option("--lambda", o->lambda, "Tikhonov weight (0 = none) with --lambda-rule fixed")->capture_default_str();
  sub->add_option("--lambda-rule", o->lambda_rule, "fixed or gcv")->capture_default_str();
  sub->add_option("--regulariser", o->regulariser, "ridge or smoothness")->capture_default_str();
  sub->add_option("--target", o->target, "fitted quantity: brdf, brdf-coscos or brdf-coscos-soft (f sqrt(cos^2 + 0.02^2) per direction: brdf-coscos with a finite f at the horizon)")->capture_default_str();
  sub->add_option("--rcond", o->rcond, "relative singular value threshold of rank-revealing solvers")->capture_default_str();
  sub->add_option("--channel", o->channel, "fit only this channel");
  sub->add_option("--threads", o->threads, "worker threads per rank (default: HSHFIT_THREADS, else 1)")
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

void AddProvenance(Model* m, const std::string& input) {
  m->strings["software_version"] = "hshfit-mpi " HSHFIT_VERSION;
  m->strings["command_line"] = CommandLine();
  m->strings["input_file"] = input;
  m->strings["input_sha256"] = Sha256File(input);
}

}  // namespace hshfit::mpi
