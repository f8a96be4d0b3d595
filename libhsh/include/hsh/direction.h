// Directions on the hemisphere and batches of incident/outgoing pairs.
//
// Convention (CONVENTIONS.md section 1): a direction is (theta, phi) in
// radians, theta in [0, pi/2] from the surface normal, phi in [0, 2 pi) in the
// tangent frame; vector form (sin t cos p, sin t sin p, cos t). Both u_i
// (towards the light) and u_o (towards the viewer) point away from the surface.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace hsh {

constexpr double kPi = 3.14159265358979323846;
// Samples with theta > pi/2 + kThetaTolerance are invalid input.
constexpr double kThetaTolerance = 1e-9;
// Grazing incidence: theta_i > 7 pi / 18 (70 degrees), CONVENTIONS 4.
constexpr double kGrazingTheta = 7.0 * kPi / 18.0;

struct Direction {
  double theta = 0.0;
  double phi = 0.0;
};

inline Eigen::Vector3d ToCartesian(const Direction& d) {
  const double s = std::sin(d.theta);
  return {s * std::cos(d.phi), s * std::sin(d.phi), std::cos(d.theta)};
}

// Inverse of ToCartesian for a unit vector with z >= 0; phi wrapped to [0, 2 pi).
inline Direction FromCartesian(const Eigen::Vector3d& v) {
  Direction d;
  d.theta = std::atan2(std::hypot(v.x(), v.y()), v.z());
  d.phi = std::atan2(v.y(), v.x());
  if (d.phi < 0) d.phi += 2 * kPi;
  return d;
}

// A batch of S (u_i, u_o) pairs, stored as four contiguous arrays so batch
// kernels read them with unit stride.
struct DirectionPairs {
  Eigen::VectorXd theta_i, phi_i, theta_o, phi_o;

  DirectionPairs() = default;
  explicit DirectionPairs(Eigen::Index n)
      : theta_i(n), phi_i(n), theta_o(n), phi_o(n) {}
  Eigen::Index size() const { return theta_i.size(); }
  void resize(Eigen::Index n) {
    theta_i.resize(n); phi_i.resize(n); theta_o.resize(n); phi_o.resize(n);
  }
  void set(Eigen::Index s, const Direction& in, const Direction& out) {
    theta_i[s] = in.theta; phi_i[s] = in.phi; theta_o[s] = out.theta; phi_o[s] = out.phi;
  }
  Direction in(Eigen::Index s) const { return {theta_i[s], phi_i[s]}; }
  Direction out(Eigen::Index s) const { return {theta_o[s], phi_o[s]}; }
  // The same pairs with u_i and u_o exchanged (the Helmholtz swap).
  DirectionPairs Swapped() const {
    DirectionPairs r;
    r.theta_i = theta_o; r.phi_i = phi_o; r.theta_o = theta_i; r.phi_o = phi_i;
    return r;
  }
  // Rows [begin, begin + count).
  DirectionPairs Slice(Eigen::Index begin, Eigen::Index count) const {
    DirectionPairs r;
    r.theta_i = theta_i.segment(begin, count); r.phi_i = phi_i.segment(begin, count);
    r.theta_o = theta_o.segment(begin, count); r.phi_o = phi_o.segment(begin, count);
    return r;
  }
};

}  // namespace hsh
