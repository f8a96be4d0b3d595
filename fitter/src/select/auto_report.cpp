// AutoReport's summaries and the fit options of its choice (model_selection.h).
#include <algorithm>
#include <sstream>

#include "hsh/family.h"
#include "hshfit/model_selection.h"
#include "internal/fit_with_solver.h"

namespace hshfit {
namespace {

// The unwarped, uncapped identity-linked candidate of c's family, order and target,
// if it was scored and c is not it.
const Candidate* PlainOf(const std::vector<Candidate>& all, const Candidate& c) {
  if (c.theta_h_warp == 1.0 && !c.caps.any() && c.link == Link::kIdentity) return nullptr;
  for (const Candidate& x : all)
    if (x.family == c.family && x.order == c.order && x.target == c.target && x.theta_h_warp == 1.0 &&
        !x.caps.any() && x.link == Link::kIdentity)
      return &x;
  return nullptr;
}

}  // namespace

std::string AutoReport::Warning() const {
  if (!(best.score > 0.25)) return "";
  return "no candidate predicts held-out " + std::string(fold_kind == FoldKind::kIncidence ? "incidences" : "samples") +
         " to better than " + std::to_string(int(100 * best.score + 0.5)) +
         " % rel_rms: the data cannot support a model that is trustworthy away from the measured samples";
}

std::string AutoReport::FullReport() const {
  std::ostringstream h;
  if (const std::string w = Warning(); !w.empty()) h << "  warning: " << w << "\n";
  h.precision(4);
  h << "model selection (" << candidates.size() << " candidates, " << time_s << " s): " << fold_reason << "\n";
  h << "  anisotropy: " << (anisotropy_tested ? anisotropy.reason : anisotropy_note);
  if (anisotropy_tested && !anisotropy_note.empty()) h << " (" << anisotropy_note << ")";
  h << "\n";
  for (const auto& rj : rejected) h << "  rejected " << hsh::ToString(rj.family) << ": " << rj.reason << "\n";
  if (!screened.empty()) {
    h << "  screened (not scored beyond their orders of <= 100 functions):";
    for (size_t i = 0; i < screened.size(); ++i) h << (i ? ", " : " ") << screened[i];
    h << "\n";
  }
  if (!theta_h_warps.empty()) {
    h << "  variants: half/difference families at theta_h warps";
    for (size_t k = 0; k < theta_h_warps.size(); ++k) h << (k ? ", " : " ") << theta_h_warps[k];
    h << "\n";
  }
  if (n_log_link_scored > 0)
    h << "  log link: scored for the " << n_log_link_scored << " best candidate" << (n_log_link_scored > 1 ? "s" : "")
      << " (" << log_link_time_s << " s)\n";
  const Stability& st = stability;
  h << "  chosen by the " << rule << " rule" << (st.fallback ? " and the stability checks" : "") << ": "
    << hsh::ToString(chosen.family) << " order " << chosen.order << VariantText(chosen) << " ("
    << chosen.n_coefficients << " coefficients, target " << ToString(chosen.target) << ", lambda " << chosen.lambda
    << "), CV rel_rms " << chosen.score << " +- " << chosen.score_se;
  if (const Candidate* p = PlainOf(candidates, chosen))
    h << " (unwarped, uncapped, identity link: " << p->score << " +- " << p->score_se << ")";
  h << "\n";
  if (st.checked) {
    h << "  stability: " << (st.supported ? "supported" : "not supported") << " (f = 0 scores " << st.zero_score
      << "), physical checks of the choice " << (st.physics_pass ? "pass" : "fail") << " (min f "
      << st.physics.min_value << ", albedo max " << st.physics.albedo_max << ")\n";
    if (!st.verdict.empty()) h << "  verdict: " << st.verdict << "\n";
  }
  const Pruning& p = pruning;
  if (pruned)
    h << "  pruning: kept " << p.n_after << " of " << p.n_before << " functions (dropped " << p.n_before - p.n_after
      << "), CV rel_rms " << p.score_before << " +- " << p.score_se_before << " -> " << p.score_after << " +- "
      << p.score_se_after << "\n";
  if (!pruning_verdict.empty()) h << "  pruning verdict: " << pruning_verdict << "\n";
  if (plausible)
    h << "  plausible: the final fit is constrained (f >= 0 up to the horizon, albedo <= " << max_albedo
      << "); the order was judged unconstrained, the pruning under the constraints\n";
  h << "  runner-ups:\n";
  for (size_t k = 0; k < candidates.size() && k < 8; ++k) {
    const auto& c = candidates[k];
    h << "    " << hsh::ToString(c.family) << " order " << c.order << VariantText(c) << " " << ToString(c.target) << ": "
      << c.n_coefficients << " coefficients, CV rel_rms " << c.score << " +- " << c.score_se << "\n";
  }
  return h.str();
}

std::string VariantText(const Candidate& c) {
  std::ostringstream os;
  if (c.theta_h_warp != 1.0) os << " warp " << c.theta_h_warp;
  if (c.caps.theta_d >= 0) os << " theta_d order " << c.caps.theta_d;
  if (c.caps.phi_d >= 0) os << " phi_d order " << c.caps.phi_d;
  if (c.link != Link::kIdentity) os << " link " << ToString(c.link);
  return os.str();
}

std::string AutoChoiceText(const AutoReport& r) {
  const Candidate& c = r.chosen;
  std::ostringstream os;
  os.precision(4);
  os << hsh::ToString(c.family) << " order " << c.order << VariantText(c) << " " << ToString(c.target) << ", "
     << r.pruning.n_after << " of " << c.n_coefficients << " coefficients, CV rel_rms " << c.score << " +- "
     << c.score_se;
  if (const Candidate* p = PlainOf(r.candidates, c))
    os << " (unwarped, uncapped, identity link: " << p->score << " +- " << p->score_se << ")";
  return os.str();
}

FitOptions CandidateFitOptions(const Candidate& c, FitOptions base) {
  base.family = c.family;
  base.order = c.order;
  base.target = c.target;
  base.theta_h_warp = c.theta_h_warp;
  base.caps = c.caps;
  base.link = c.link;
  base.regulariser = Regulariser::kSmoothness;
  base.lambda_rule = LambdaRule::kFixed;
  base.lambda = c.lambda;
  base.columns.clear();
  // Householder QR (when asked for) has no rank threshold, and a smooth model
  // of scattered data may be rank deficient without its penalty (lambda = 0
  // is on the selection's grid): the rank-revealing cod instead. The default
  // auto makes that switch itself (fit.cpp, ChooseSolver).
  if (c.n_coefficients > 1 && base.solver.solver == Solver::kQr) base.solver.solver = Solver::kCod;
  return base;
}

FitOptions ChosenFitOptions(const AutoReport& r, FitOptions base) {
  base = CandidateFitOptions(r.chosen, std::move(base));
  base.fold_kind = r.fold_kind;
  base.folds = r.n_folds;
  base.validate = true;
  base.validation_fold = r.fold;  // held-out errors over the selection's own folds
  base.held_out_noise = true;     // intervals that know the model's error: a small part of a selection's cost
  if (r.pruning.n_after < r.pruning.n_before) base.columns = r.pruning.kept;
  base.plausible = r.plausible && base.link == Link::kIdentity;  // a log-linked model is positive by construction
  if (r.plausible) base.max_albedo = std::max(base.max_albedo, r.max_albedo);
  return base;
}

FitReport FitChosen(const Measurements& data, const AutoReport& r, FitOptions base) {
  return internal::FitWithPlausibleSolver(data, ChosenFitOptions(r, std::move(base)),
                                          r.work ? &r.work->solver : nullptr);
}

}  // namespace hshfit
