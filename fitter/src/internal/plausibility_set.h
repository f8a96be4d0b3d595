// Private: where physical plausibility is enforced (plausible_fit.h) and
// checked (physical_checks.h), so that the constraint and the check look at
// the same directions.
//
// - PlausibilityPairs: direction pairs (u_i, u_o), theta in [0, top]
//   degrees (grazing included: ~11 % of them within 10 degrees of the
//   horizon): a regular grid, Halton points between its nodes, and a grid
//   in half/difference angles (theta_h on MERL's sqrt spacing). The fit
//   enforces f >= 0 up to the horizon (top 90 degrees, in the target's
//   units: f cos theta_i cos theta_o >= 0 is f >= 0 wherever f is defined,
//   and at the horizon keeps a cos-cos model from dividing a negative
//   value by cos -> 0); the checks report min f in BRDF units, up to 89.9.
//   Isotropic families depend on (theta_i, theta_o, |phi_o - phi_i|) only, so
//   their pairs have phi_i = 0, phi_o in [0, pi]; anisotropic ones cover
//   phi_i, phi_o in [0, 2 pi). Reciprocity (f(u_i, u_o) = f(u_o, u_i), exact
//   for every model) lets the grid keep theta_i <= theta_o.
// - AlbedoIncidences: incidences u_i, theta_i in [0, 89] degrees (every 2
//   degrees; anisotropic: every 5 degrees at 12 azimuths), at which the
//   directional albedo a(u_i) = int f(u_i, u_o) cos theta_o d omega_o is
//   enforced and checked, by the product rule over u_o of AlbedoQuadrature
//   (32 Gauss-Legendre nodes in cos theta_o x 56 azimuths, 112 when
//   anisotropic, graded toward the forward direction; plausibility_set.cpp).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "hsh/direction.h"
#include "hsh/quadrature.h"
#include "hshfit/model.h"

namespace hshfit::internal {

constexpr double kConstraintTopDeg = 90.0;
constexpr double kCheckTopDeg = 89.9;
hsh::DirectionPairs PlausibilityPairs(bool isotropic, double top_deg);
// A second, larger set (Halton points of other bases, a quarter of them with
// both directions within 10 degrees of the horizon: ~200k pairs) on which a
// plausible fit verifies its solution before it stops.
hsh::DirectionPairs VerificationPairs(bool isotropic);
std::vector<hsh::Direction> AlbedoIncidences(bool isotropic);
// Azimuths relative to the incidence's (AlbedoOperator adds phi_i); the
// isotropic rule covers [0, pi] with doubled weights.
const hsh::HemisphereQuadrature& AlbedoQuadrature(bool isotropic);

// Rows of a model's fitted quantity at pairs x: the design in the target's
// units (f, or f cos theta_i cos theta_o), K columns.
using DesignRows = std::function<Eigen::MatrixXd(const hsh::DirectionPairs&)>;

// The same rows in BRDF units (f = D c): divided by cos theta_i cos theta_o
// for the brdf_cos_cos target.
Eigen::MatrixXd BrdfRows(const DesignRows& design, Target target, const hsh::DirectionPairs& x);

// Albedo operator (incidences x K): row b maps coefficients to
// a(u_i^b) = sum_q w_q cos theta_q f(u_i^b, u_q), one incidence's
// quadrature design at a time.
// `isotropic`: the model depends on |phi_o - phi_i| only (the half-range rule).
Eigen::MatrixXd AlbedoOperator(const DesignRows& design, Target target, const std::vector<hsh::Direction>& incidences,
                               bool isotropic);

}  // namespace hshfit::internal
