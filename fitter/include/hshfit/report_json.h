// The JSON of fit and model-selection reports: the `--json` output of
// `hshfit fit` and `hshfit-mpi`, and the `report` of the Python module.
// This header is the contract's home (CONVENTIONS 7); keys are only added.
//
// Fit (FitReportJson): basis, order, n_coefficients, n_samples, lambda,
// lambda_rule, regulariser, solver (the one that ran), target, condition,
// rank, solver_rank (rank-revealing solvers), dof, design_zero_fraction (a
// held design), residual_energy_fraction, nonreciprocal_energy_fraction
// (when computed), status ("ok" | "warnings" | "failed"), validation
// {rms, nrmse, rel_rms, max_rel, folds} (with --validate), train {rms, nrmse,
// rel_rms, max_rel} (means over channels; max_rel the largest), channels
// {NAME: {train, validation, sigma2}}, checks {min_value, negative_fraction,
// albedo_max, albedo_max_theta_i, far_fraction, far_max_ratio, far_angle_deg}
// (with the physical checks), warnings [], time_s, time_build_s,
// time_solve_s.
//
// Model selection (AutoReportJson, key "auto" of `fit --auto`): chosen
// (+ n_kept), best, candidates[] (basis, target, order, n_coefficients,
// lambda, cv_rel_rms, cv_rel_rms_se), rule, folds {kind, n, reason},
// n_scored, time_s, anisotropy {tested, order, cv_gain, cv_z, cv_p_value,
// anisotropy_l2, f_statistic, p_value, df1, df2, azimuth_spread_deg,
// determined, anisotropic, reason, note}, rejected[] {basis, reason},
// screened[] (text: the variants scored only on their probe, model_selection.h),
// stability {supported, zero_score, verdict, physics_pass, min_value,
// albedo_max, fallback}, pruning {ran, n_before, n_after, n_dropped,
// cv_rel_rms_before, cv_rel_rms_se_before, cv_rel_rms_after,
// cv_rel_rms_se_after, path[]}, warning (when no candidate predicts held-out
// data to better than 25 %).
#pragma once

#include <nlohmann/json.hpp>

#include "hshfit/error_measures.h"
#include "hshfit/fit.h"
#include "hshfit/model_selection.h"

namespace hshfit {

nlohmann::json ErrorsJson(const ErrorMeasures& e);
nlohmann::json FitReportJson(const FitReport& r);
nlohmann::json AutoReportJson(const AutoReport& r);

}  // namespace hshfit
