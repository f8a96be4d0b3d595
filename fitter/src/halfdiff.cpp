#include "halfdiff.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace hshfit::internal {
namespace {

Eigen::Vector3d RotateZ(const Eigen::Vector3d& v, double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) * v;
}
Eigen::Vector3d RotateY(const Eigen::Vector3d& v, double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()) * v;
}

// Polar angle and azimuth of any unit vector (z may be negative); phi in
// [0, 2 pi).
void Angles(const Eigen::Vector3d& v, double* theta, double* phi) {
  *theta = std::atan2(std::hypot(v.x(), v.y()), v.z());
  *phi = std::atan2(v.y(), v.x());
  if (*phi < 0) *phi += 2 * hsh::kPi;
}

}  // namespace

HalfDiff ToHalfDiff(const hsh::Direction& in, const hsh::Direction& out) {
  const Eigen::Vector3d ui = hsh::ToCartesian(in), uo = hsh::ToCartesian(out);
  const Eigen::Vector3d h = (ui + uo).normalized();
  HalfDiff hd;
  Angles(h, &hd.theta_h, &hd.phi_h);
  const Eigen::Vector3d d = RotateY(RotateZ(ui, -hd.phi_h), -hd.theta_h);
  Angles(d, &hd.theta_d, &hd.phi_d);
  return hd;
}

bool FromHalfDiff(const HalfDiff& hd, hsh::Direction* in, hsh::Direction* out) {
  const Eigen::Vector3d d(std::sin(hd.theta_d) * std::cos(hd.phi_d),
                          std::sin(hd.theta_d) * std::sin(hd.phi_d), std::cos(hd.theta_d));
  const Eigen::Vector3d ui = RotateZ(RotateY(d, hd.theta_h), hd.phi_h);
  const Eigen::Vector3d h = RotateZ(RotateY(Eigen::Vector3d::UnitZ(), hd.theta_h), hd.phi_h);
  const Eigen::Vector3d uo = 2 * ui.dot(h) * h - ui;
  double ti, pi, to, po;
  Angles(ui, &ti, &pi);
  Angles(uo, &to, &po);
  const double limit = hsh::kPi / 2 + hsh::kThetaTolerance;
  *in = {std::min(ti, hsh::kPi / 2), pi};
  *out = {std::min(to, hsh::kPi / 2), po};
  return ti <= limit && to <= limit;
}

}  // namespace hshfit::internal
