// What the constrained (physically plausible) fit did: FitOptions::plausible.
//
// The linear fit c minimises the penalised weighted least-squares objective
//   J(c) = ||W (A c - y)||^2 + c^T D c        (D = diag(penalty))
// subject to
//   f(u_i, u_o) = B(u_i, u_o) c >= 0  at every pair of a dense set
//     (PlausibilityPairs: 58 301 pairs for the isotropic families, more for
//     the anisotropic ones, theta up to the horizon, grazing included; as
//     f cos theta_i cos theta_o >= 0 for the brdf_cos_cos target),
//   a(u_i) = int f cos theta_o d omega_o <= max_albedo  at every incidence
//     of AlbedoIncidences (theta_i up to 89 degrees; the rule of internal/plausibility_set.h).
// Both are linear in c, so this is a convex QP; the model stays in the
// reciprocal basis, so reciprocity stays exact. It is solved by constraint
// generation: the least-distance problem
//   min ||R (c - c_u)||  subject to the violated constraints found so far
// (R^T R = A^T W^2 A + D, c_u the unconstrained solution; Lawson & Hanson's
// LDP via NNLS, warm-started from the last solution's active set) is
// re-solved after adding the most violated constraints of the whole set and
// the dips found between its nodes, until none is violated (by more than
// 1e-7 of the model's largest value over the set, or of max_albedo; dips
// and a 200k-pair verification set by more than 1e-6).
#pragma once

namespace hshfit {

struct PlausibleFit {
  bool applied = false;            // the fit was constrained (FitOptions::plausible)
  double max_albedo = 1.0;
  int n_pairs = 0;                 // pairs where f >= 0 is enforced
  int n_incidences = 0;            // incidences where albedo <= max_albedo is enforced
  int active_nonnegative = 0;      // active constraints at the solution, all channels
  int active_albedo = 0;
  int rounds = 0;                  // constraint-generation rounds (largest over channels)
  double unconstrained_min = 0;            // min of the unconstrained fit over the pairs (target units)
  double unconstrained_albedo_max = 0;     // its largest albedo over the incidences
  double objective_increase = 0;   // (J(c) - J(c_u)) / ||W y||^2, all channels
  double ridge = 0;                // added to the normal matrix's diagonal when it was singular
  // The constraint generation stopped at its round limit: the largest
  // violation left on the set (relative to the largest value, or to
  // max_albedo), and a warning in the fit's report.
  bool converged = true;
  double unconverged_violation = 0;
  bool active() const { return active_nonnegative + active_albedo > 0; }
};

}  // namespace hshfit
