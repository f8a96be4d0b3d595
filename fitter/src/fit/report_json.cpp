#include "hshfit/report_json.h"

#include <cmath>

#include "hsh/family.h"
#include "hsh/hsh.h"

namespace hshfit {

nlohmann::json ErrorsJson(const ErrorMeasures& e) {
  return {{"rms", e.rms}, {"nrmse", e.nrmse}, {"rel_rms", e.rel_rms}, {"max_rel", e.max_rel}};
}

nlohmann::json FitReportJson(const FitReport& r) {
  const Model& m = r.model;
  nlohmann::json j;
  j["basis"] = hsh::ToString(m.family);
  j["order"] = m.order;
  j["n_coefficients"] = m.n_coefficients();
  j["n_samples"] = r.n_samples;
  j["lambda"] = r.lambda;
  j["lambda_rule"] = r.lambda_rule;
  const auto reg = m.strings.find("regulariser");
  j["regulariser"] = reg == m.strings.end() ? std::string() : reg->second;
  j["solver"] = m.solver;
  j["solver_reason"] = r.solver_reason;
  j["target"] = ToString(m.target);
  j["theta_h_warp"] = m.theta_h_warp;
  j["theta_d_order"] = m.caps.theta_d;
  j["phi_d_order"] = m.caps.phi_d;
  j["link"] = ToString(m.link);
  j["status"] = ToString(r.status);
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
    j["validation"] = ErrorsJson(r.MeanValidation());
    j["validation"]["folds"] = r.validation_folds;
  }
  for (const auto& ch : r.channels) {
    j["channels"][ch.name]["train"] = ErrorsJson(ch.train);
    j["channels"][ch.name]["sigma2"] = ch.sigma2;
  }
  j["train"] = ErrorsJson(r.MeanTrain());
  if (r.physics_checked) {
    j["checks"] = {{"min_value", r.physics.min_value},
                   {"negative_fraction", r.physics.negative_fraction},
                   {"albedo_max", r.physics.albedo_max},
                   {"albedo_max_theta_i", r.physics.albedo_max_theta_i},
                   {"far_fraction", r.physics.far_fraction},
                   {"far_max_ratio", r.physics.far_max_ratio},
                   {"far_angle_deg", r.physics.far_angle}};
  }
  if (r.plausible.applied) {
    const PlausibleFit& q = r.plausible;
    j["plausible"] = {{"max_albedo", q.max_albedo},
                      {"n_pairs", q.n_pairs},
                      {"n_incidences", q.n_incidences},
                      {"active_nonnegative", q.active_nonnegative},
                      {"active_albedo", q.active_albedo},
                      {"rounds", q.rounds},
                      {"unconstrained_min_value", q.unconstrained_min},
                      {"unconstrained_albedo_max", q.unconstrained_albedo_max},
                      {"objective_increase", q.objective_increase},
                      {"ridge", q.ridge},
                      {"converged", q.converged},
                      {"unconverged_violation", q.unconverged_violation}};
  }
  j["warnings"] = r.warnings;
  j["time_s"] = r.time_total_s;
  j["time_build_s"] = r.time_build_s;
  j["time_solve_s"] = r.time_solve_s;
  return j;
}

nlohmann::json AutoReportJson(const AutoReport& ar) {
  nlohmann::json jauto;
  auto cand = [](const Candidate& c) {
    return nlohmann::json{{"basis", hsh::ToString(c.family)}, {"target", ToString(c.target)}, {"order", c.order},
                          {"n_coefficients", c.n_coefficients}, {"lambda", c.lambda}, {"cv_rel_rms", c.score},
                          {"cv_rel_rms_se", c.score_se}, {"theta_h_warp", c.theta_h_warp},
                          {"theta_d_order", c.caps.theta_d}, {"phi_d_order", c.caps.phi_d},
                          {"link", ToString(c.link)}};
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
  jauto["theta_h_warps"] = ar.theta_h_warps;
  jauto["log_link"] = {{"n_scored", ar.n_log_link_scored}, {"time_s", ar.log_link_time_s}};
  const AnisotropyTest& t = ar.anisotropy;
  jauto["anisotropy"] = {{"tested", ar.anisotropy_tested}};
  if (ar.anisotropy_tested) {
    jauto["anisotropy"].update({{"order", t.order}, {"anisotropy_l2", t.anisotropy_l2}, {"cv_gain", t.cv_gain},
                                {"cv_z", num(t.cv_z)}, {"cv_p_value", num(t.cv_p_value)},
                                {"f_statistic", num(t.f_statistic)}, {"p_value", num(t.p_value)}, {"df1", t.df1},
                                {"df2", t.df2}, {"azimuth_spread_deg", t.azimuth_spread * 180 / hsh::kPi},
                                {"determined", t.determined}, {"anisotropic", t.anisotropic}, {"reason", t.reason}});
  } else {
    jauto["anisotropy"]["reason"] = ar.anisotropy_note;
  }
  if (!ar.anisotropy_note.empty()) jauto["anisotropy"]["note"] = ar.anisotropy_note;
  jauto["rejected"] = nlohmann::json::array();
  for (const auto& rj : ar.rejected) jauto["rejected"].push_back({{"basis", hsh::ToString(rj.family)}, {"reason", rj.reason}});
  jauto["screened"] = ar.screened;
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
  jauto["pruning"]["verdict"] = ar.pruning_verdict;
  jauto["plausible"] = {{"constrained", ar.plausible}, {"max_albedo", ar.max_albedo}};
  jauto["pruning"]["path"] = nlohmann::json::array();
  for (const auto& s : p.path)
    jauto["pruning"]["path"].push_back(
        {{"n_coefficients", s.n_coefficients}, {"cv_rel_rms", s.score}, {"cv_rel_rms_se", s.score_se}});
  if (const std::string w = ar.Warning(); !w.empty()) jauto["warning"] = w;
  return jauto;
}

}  // namespace hshfit
