// FitReport's status and its human summaries (fit.h).
#include <algorithm>
#include <sstream>

#include "internal/enum_names.h"
#include "hsh/family.h"
#include "hshfit/fit.h"

namespace hshfit {
namespace {

constexpr internal::EnumName<FitStatus> kStatuses[] = {
    {FitStatus::kOk, "ok"}, {FitStatus::kWarnings, "warnings"}, {FitStatus::kFailed, "failed"}};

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

std::string Attribute(const Model& m, const std::string& key) {
  const auto it = m.strings.find(key);
  return it == m.strings.end() ? std::string() : it->second;
}

// " (theta_h warp G)", " log link": what sets the model apart from its
// family's plain linear one; "" for that.
std::string Variant(const Model& m) {
  std::string v;
  if (m.theta_h_warp != 1.0) v += " (theta_h warp " + std::to_string(m.theta_h_warp) + ")";
  if (m.caps.theta_d >= 0) v += " theta_d order " + std::to_string(m.caps.theta_d);
  if (m.caps.phi_d >= 0) v += " phi_d order " + std::to_string(m.caps.phi_d);
  if (m.link != Link::kIdentity) v += " " + ToString(m.link) + " link";
  return v;
}

}  // namespace

std::string ToString(FitStatus s) { return internal::EnumToString(kStatuses, s, "fit status"); }

ErrorMeasures FitReport::MeanTrain() const {
  std::vector<ErrorMeasures> e;
  for (const auto& ch : channels) e.push_back(ch.train);
  return MeanOverChannels(e);
}

ErrorMeasures FitReport::MeanValidation() const { return MeanOverChannels(validation); }

std::string FitReport::BriefReport() const {
  std::ostringstream h;
  h.precision(4);
  if (status == FitStatus::kFailed) return "fit failed: " + message;
  h << hsh::ToString(model.family) << " order " << model.order << Variant(model) << ": " << model.n_coefficients()
    << " coefficients x " << channels.size() << " channel(s) from " << n_samples << " samples, solver "
    << model.solver;
  for (const auto& ch : channels) h << "; " << ch.name << " train rms " << ch.train.rms << ", rel_rms " << ch.train.rel_rms;
  return h.str();
}

std::string FitReport::FullReport() const {
  if (status == FitStatus::kFailed) return BriefReport() + "\n";
  const Model& m = model;
  std::ostringstream h;
  h.precision(4);
  h << hsh::ToString(m.family) << " order " << m.order << Variant(m) << ": " << m.n_coefficients() << " coefficients x "
    << channels.size() << " channel(s) from " << n_samples << " samples, solver " << m.solver << ", lambda "
    << lambda << " (" << lambda_rule << ", " << Attribute(m, "regulariser") << ")\n";
  h << "  condition " << condition << ", rank " << rank << " of " << m.n_coefficients() << ", dof " << dof << "\n";
  if (!solver_reason.empty()) h << "  solver " << m.solver << ": " << solver_reason << "\n";
  for (size_t c = 0; c < validation.size(); ++c)
    h << "  " << channels[c].name << ": held-out (" << validation_folds << ") rms " << validation[c].rms
      << ", nrmse " << validation[c].nrmse << ", rel_rms " << validation[c].rel_rms << "\n";
  for (const auto& ch : channels)
    h << "  " << ch.name << ": train rms " << ch.train.rms << ", nrmse " << ch.train.nrmse << ", rel_rms "
      << ch.train.rel_rms << ", max_rel " << ch.train.max_rel << "\n";
  h << "  residual energy " << 100 * residual_energy_fraction << " %";
  if (nonreciprocal_energy_fraction >= 0)
    h << ", of which non-reciprocal (removed by the projection) " << 100 * nonreciprocal_energy_fraction << " %";
  if (const auto it = m.numbers.find("nonreciprocal_complement_order");
      nonreciprocal_energy_fraction >= 0 && it != m.numbers.end() && it->second < m.order)
    h << " (complement of order " << it->second << ")";
  h << "\n";
  if (plausible.applied) {
    h << "  plausible: f >= 0 at " << plausible.n_pairs << " pairs (up to the horizon), albedo <= "
      << plausible.max_albedo << " at " << plausible.n_incidences << " incidences; ";
    if (plausible.active())
      h << plausible.active_nonnegative << " f >= 0 and " << plausible.active_albedo
        << " albedo constraints active (unconstrained: min of the fitted quantity " << plausible.unconstrained_min << ", albedo max "
        << plausible.unconstrained_albedo_max << "), training objective +" << 100 * plausible.objective_increase
        << " % of ||y||^2\n";
    else
      h << "none active (the unconstrained fit is plausible)\n";
  }
  if (physics_checked)
    h << "  checks: min f " << physics.min_value << ", albedo max " << physics.albedo_max << ", "
      << 100 * physics.far_fraction << " % of the domain farther than " << physics.far_angle
      << " deg from any sample (max |f| there " << physics.far_max_ratio << " x data max)\n";
  h << "  time " << time_total_s << " s";
  return h.str();
}

}  // namespace hshfit
