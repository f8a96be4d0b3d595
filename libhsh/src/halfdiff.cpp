#include "hsh/halfdiff.h"

#include <algorithm>
#include <cmath>

namespace hsh {
namespace {

// atan2 wrapped to [0, 2 pi); 0 for the zero vector (whatever the signs of
// the zeros, which atan2 would turn into pi).
double Azimuth(double y, double x) {
  if (x == 0 && y == 0) return 0.0;
  double phi = std::atan2(y, x);
  if (phi < 0) phi += 2 * kPi;
  return phi >= 2 * kPi ? 0.0 : phi;  // -tiny + 2 pi rounds to 2 pi
}

double Polar(const Eigen::Vector3d& v) { return std::atan2(std::hypot(v.x(), v.y()), v.z()); }

// cos/sin of the polar angle and the azimuth of h = s / |s| (s = u_i + u_o),
// straight from the components; the normal when s = 0.
struct Frame {
  double ct = 1, st = 0, cp = 1, sp = 0;
};

Frame FrameOf(const Eigen::Vector3d& s) {
  Frame f;
  const double rho = std::hypot(s.x(), s.y());
  const double len = std::hypot(rho, s.z());
  if (len == 0) return f;
  f.ct = s.z() / len;
  f.st = rho / len;
  if (rho > 0) {
    f.cp = s.x() / rho;
    f.sp = s.y() / rho;
  }
  return f;
}

// R_y(theta_h) R_z(phi_h) v: from the h frame back to the surface frame.
Eigen::Vector3d ToSurface(const Frame& f, const Eigen::Vector3d& v) {
  const double wx = f.ct * v.x() + f.st * v.z();
  const double wz = -f.st * v.x() + f.ct * v.z();
  return {f.cp * wx - f.sp * v.y(), f.sp * wx + f.cp * v.y(), wz};
}

Direction AnglesOf(const Eigen::Vector3d& v) { return {Polar(v), Azimuth(v.y(), v.x())}; }

}  // namespace

HalfDiff ToHalfDiff(const Eigen::Vector3d& u_i, const Eigen::Vector3d& u_o) {
  const Eigen::Vector3d s = u_i + u_o;
  const Frame f = FrameOf(s);
  HalfDiff hd;
  // u_o = -u_i: no half vector; h = normal by convention (atan2(0, -0) = pi).
  const bool degenerate = s.x() == 0 && s.y() == 0 && s.z() == 0;
  hd.theta_h = degenerate ? 0.0 : Polar(s);
  hd.phi_h = Azimuth(s.y(), s.x());
  // R_z(-phi_h), then R_y(-theta_h).
  const double wx = f.cp * u_i.x() + f.sp * u_i.y();
  const double wy = -f.sp * u_i.x() + f.cp * u_i.y();
  const double dx = f.ct * wx - f.st * u_i.z();
  // theta_d is half the angle between u_i and u_o: from |u_i - u_o| and
  // |u_i + u_o| it stays accurate to an ulp where h itself is ill-conditioned
  // (u_o ~ -u_i, |u_i + u_o| -> 0), and is exactly 0 for u_i = u_o.
  hd.theta_d = std::atan2((u_i - u_o).norm(), s.norm());
  hd.phi_d = Azimuth(wy, dx);
  return hd;
}

HalfDiff ToHalfDiff(const Direction& in, const Direction& out) {
  return ToHalfDiff(ToCartesian(in), ToCartesian(out));
}

void FromHalfDiff(const HalfDiff& hd, Eigen::Vector3d* u_i, Eigen::Vector3d* u_o) {
  Frame f;
  f.ct = std::cos(hd.theta_h);
  f.st = std::sin(hd.theta_h);
  f.cp = std::cos(hd.phi_h);
  f.sp = std::sin(hd.phi_h);
  const double sd = std::sin(hd.theta_d);
  const Eigen::Vector3d d(sd * std::cos(hd.phi_d), sd * std::sin(hd.phi_d), std::cos(hd.theta_d));
  *u_i = ToSurface(f, d);
  // u_o is the reflection of u_i about h: in the h frame, (-d_x, -d_y, d_z).
  *u_o = ToSurface(f, Eigen::Vector3d(-d.x(), -d.y(), d.z()));
}

bool FromHalfDiff(const HalfDiff& hd, Direction* in, Direction* out) {
  Eigen::Vector3d ui, uo;
  FromHalfDiff(hd, &ui, &uo);
  *in = AnglesOf(ui);
  *out = AnglesOf(uo);
  const double limit = kPi / 2 + kThetaTolerance;
  if (in->theta > limit || out->theta > limit) return false;
  in->theta = std::min(in->theta, kPi / 2);
  out->theta = std::min(out->theta, kPi / 2);
  return true;
}

HalfDiffBatch ToHalfDiff(const DirectionPairs& x) {
  HalfDiffBatch hd(x.size());
  for (Eigen::Index s = 0; s < x.size(); ++s) hd.set(s, ToHalfDiff(x.in(s), x.out(s)));
  return hd;
}

double WarpThetaH(double theta_h, double gamma) {
  if (gamma == 1.0) return theta_h;
  return (kPi / 2) * std::pow(theta_h / (kPi / 2), gamma);
}

double UnwarpThetaH(double u, double gamma) {
  if (gamma == 1.0) return u;
  return (kPi / 2) * std::pow(u / (kPi / 2), 1.0 / gamma);
}

bool ValidThetaHWarp(double gamma) { return std::isfinite(gamma) && gamma > 0 && gamma <= 1; }

DirectionPairs FromHalfDiff(const HalfDiffBatch& hd, std::vector<bool>* above_horizon) {
  DirectionPairs x(hd.size());
  if (above_horizon) above_horizon->assign(static_cast<size_t>(hd.size()), false);
  for (Eigen::Index s = 0; s < hd.size(); ++s) {
    Direction in, out;
    const bool ok = FromHalfDiff(hd[s], &in, &out);
    if (above_horizon) (*above_horizon)[static_cast<size_t>(s)] = ok;
    x.set(s, in, out);
  }
  return x;
}

}  // namespace hsh
