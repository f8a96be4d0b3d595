#include "fit_report_json.h"

#include <algorithm>

#include "hsh/family.h"

namespace hshfit {

nlohmann::json ErrorsJson(const ErrorMeasures& e) {
  return {{"rms", e.rms}, {"nrmse", e.nrmse}, {"rel_rms", e.rel_rms}, {"max_rel", e.max_rel}};
}

namespace {
// Mean of rms, nrmse and rel_rms over channels; max_rel is the largest.
ErrorMeasures MeanOverChannels(const std::vector<ErrorMeasures>& e) {
  ErrorMeasures m;
  const double n = double(e.size());
  for (const ErrorMeasures& c : e) {
    m.rms += c.rms / n;
    m.nrmse += c.nrmse / n;
    m.rel_rms += c.rel_rms / n;
    m.max_rel = std::max(m.max_rel, c.max_rel);
  }
  return m;
}
}  // namespace

nlohmann::json FitReportJson(const FitReport& r, const FitOptions& f, const Model& written) {
  nlohmann::json j;
  j["basis"] = hsh::ToString(f.family);
  j["order"] = f.order;
  j["n_coefficients"] = written.n_coefficients();
  j["n_samples"] = r.n_samples;
  j["lambda"] = r.lambda;
  j["lambda_rule"] = r.lambda_rule;
  j["regulariser"] = ToString(f.regulariser);
  j["solver"] = written.solver;
  j["target"] = ToString(f.target);
  j["theta_h_warp"] = f.theta_h_warp;
  j["link"] = ToString(f.link);
  j["condition"] = r.condition;
  j["rank"] = r.rank;
  if (r.solver_rank >= 0) j["solver_rank"] = r.solver_rank;
  j["dof"] = r.dof;
  if (r.design_zero_fraction >= 0) j["design_zero_fraction"] = r.design_zero_fraction;
  j["residual_energy_fraction"] = r.residual_energy_fraction;
  if (r.nonreciprocal_energy_fraction >= 0) j["nonreciprocal_energy_fraction"] = r.nonreciprocal_energy_fraction;
  if (!r.validation.empty()) {
    for (size_t c = 0; c < r.validation.size(); ++c)
      j["channels"][r.channels[c].name]["validation"] = ErrorsJson(r.validation[c]);
    j["validation"] = ErrorsJson(MeanOverChannels(r.validation));
    j["validation"]["folds"] = r.validation_folds;
  }
  std::vector<ErrorMeasures> train;
  for (const auto& ch : r.channels) {
    j["channels"][ch.name]["train"] = ErrorsJson(ch.train);
    j["channels"][ch.name]["sigma2"] = ch.sigma2;
    train.push_back(ch.train);
  }
  j["train"] = ErrorsJson(MeanOverChannels(train));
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

}  // namespace hshfit
