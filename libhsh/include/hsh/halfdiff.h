// Rusinkiewicz half/difference coordinates (CONVENTIONS.md section 3).
//
//   h = normalised(u_i + u_o),   theta_h = polar angle of h,
//   phi_h = atan2(h_y, h_x)      (= 0 when h is the normal),
//   d = R_y(-theta_h) R_z(-phi_h) u_i   (u_i in the frame where h is the pole),
//   theta_d = polar angle of d,  phi_d = atan2(d_y, d_x).
//
// Azimuths are returned in [0, 2 pi). Properties (tested in halfdiff_test):
// - the mirror pair (u_o = reflection of u_i about the normal) has
//   theta_h = 0 and theta_d = theta_i;
// - u_i = u_o gives theta_d = 0 and h = u_i;
// - swapping u_i and u_o keeps (theta_h, phi_h, theta_d) and adds pi to phi_d
//   (mod 2 pi): d of u_o is (-d_x, -d_y, d_z);
// - theta_d <= pi/2 always (u_i . h >= 0).
//
// Numerics: the rotation uses cos/sin of theta_h and phi_h taken from the
// components of u_i + u_o (no cos(atan2(...)) round trip), so h = normal is
// exact (identity rotation, phi_h = 0); theta_d = atan2(|u_i - u_o|,
// |u_i + u_o|) (half the angle between them) is accurate to an ulp
// everywhere, at the horizon included, and exactly 0 for u_i = u_o. The
// direction of h is ill-conditioned where u_o ~ -u_i (both near the
// horizon): rounding of the inputs moves it by ~eps / |u_i + u_o|, and the
// reconstructed u_o with it. The only degenerate pair, u_o = -u_i (both on
// the horizon, opposite), has no half vector; it is given h = normal
// (theta_h = phi_h = 0), d = u_i (theta_d = pi/2), which keeps the swap rule.
// phi_h (and so phi_d) is ill-conditioned as theta_h -> 0: a perturbation
// eps of the inputs moves them by ~eps / sin(theta_h). That is a property of
// the coordinates, not of the computation.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hsh/direction.h"

namespace hsh {

struct HalfDiff {
  double theta_h = 0, phi_h = 0, theta_d = 0, phi_d = 0;
};

// (u_i, u_o) -> half/difference angles. Any unit vectors are accepted (also
// below the horizon, z < 0); polar angles are then in [0, pi].
HalfDiff ToHalfDiff(const Eigen::Vector3d& u_i, const Eigen::Vector3d& u_o);
HalfDiff ToHalfDiff(const Direction& in, const Direction& out);

// Half/difference angles -> unit vectors (u_i, u_o), which may lie below the
// horizon: about a third of the (theta_h, theta_d, phi_d) box maps there.
void FromHalfDiff(const HalfDiff& hd, Eigen::Vector3d* u_i, Eigen::Vector3d* u_o);
// The same as directions. Returns true when both lie above the horizon
// (theta <= pi/2 + kThetaTolerance); their polar angles are then clamped into
// [0, pi/2]. Otherwise returns false and leaves the unclamped angles
// (theta in [0, pi]) in `in` and `out`.
bool FromHalfDiff(const HalfDiff& hd, Direction* in, Direction* out);

// Batches: element s of each array is one pair.
struct HalfDiffBatch {
  Eigen::VectorXd theta_h, phi_h, theta_d, phi_d;

  HalfDiffBatch() = default;
  explicit HalfDiffBatch(Eigen::Index n) : theta_h(n), phi_h(n), theta_d(n), phi_d(n) {}
  Eigen::Index size() const { return theta_h.size(); }
  HalfDiff operator[](Eigen::Index s) const { return {theta_h[s], phi_h[s], theta_d[s], phi_d[s]}; }
  void set(Eigen::Index s, const HalfDiff& hd) {
    theta_h[s] = hd.theta_h; phi_h[s] = hd.phi_h; theta_d[s] = hd.theta_d; phi_d[s] = hd.phi_d;
  }
};

HalfDiffBatch ToHalfDiff(const DirectionPairs& x);

// Warped half angle (CONVENTIONS 3, both half/difference families):
//   u = W_gamma(theta_h) = (pi/2) (theta_h / (pi/2))^gamma,   0 < gamma <= 1,
// which stretches small theta_h, where specular lobes live (gamma = 1/2 is
// MERL's theta_h spacing). W_gamma maps [0, pi/2] onto itself and [0, pi]
// (below-horizon pairs) monotonically; gamma = 1 returns theta_h unchanged,
// bit for bit. A function of theta_h alone: swapping u_i and u_o keeps it.
// UnwarpThetaH is its inverse, theta_h = (pi/2) (u / (pi/2))^(1/gamma).
double WarpThetaH(double theta_h, double gamma);
double UnwarpThetaH(double u, double gamma);
// Whether gamma is a valid warp exponent: finite, 0 < gamma <= 1.
bool ValidThetaHWarp(double gamma);
// Pairs of every element; `above_horizon` (optional) receives, per element,
// the return value of the scalar FromHalfDiff (unclamped angles where false).
DirectionPairs FromHalfDiff(const HalfDiffBatch& hd, std::vector<bool>* above_horizon = nullptr);

}  // namespace hsh
