#include "hshfit/sampling.h"

#include <algorithm>
#include <cmath>

#include "internal/enum_names.h"
#include "hsh/error.h"

namespace hshfit {
namespace {

using hsh::Direction;
using hsh::DirectionPairs;
using hsh::kPi;

constexpr internal::EnumName<Sampling> kSamplings[] = {
    {Sampling::kUniform, "uniform"},   {Sampling::kCosine, "cosine"},
    {Sampling::kGonio, "gonio"},       {Sampling::kInPlane, "inplane"},
    {Sampling::kHoled, "holed"},       {Sampling::kFewIncidence, "few-incidence"},
    {Sampling::kScattered, "scattered"},
};

// phi in [0, 2 pi) from a fraction u of the turn in [0, 1).
double Azimuth(double u) {
  const double phi = 2 * kPi * u;
  return phi < 2 * kPi ? phi : 0.0;
}

// theta_o midpoints (k + 1/2) (pi/2) / n.
std::vector<double> ThetaMidpoints(int n) {
  std::vector<double> t(n);
  for (int k = 0; k < n; ++k) t[k] = (k + 0.5) * (kPi / 2) / n;
  return t;
}

// All (theta_i, phi_i = 0) x (theta_o, phi_o) pairs, in that nesting order.
DirectionPairs Grid(const std::vector<double>& theta_i, const std::vector<double>& theta_o,
                    const std::vector<double>& phi_o) {
  DirectionPairs x(static_cast<Eigen::Index>(theta_i.size() * theta_o.size() * phi_o.size()));
  Eigen::Index s = 0;
  for (double ti : theta_i)
    for (double to : theta_o)
      for (double po : phi_o) x.set(s++, {ti, 0.0}, {to, po});
  return x;
}

DirectionPairs GonioGrid(const SamplingOptions& o) {
  std::vector<double> phi_o(o.n_phi_o);
  for (int j = 0; j < o.n_phi_o; ++j) phi_o[j] = 2 * kPi * j / o.n_phi_o;
  return Grid(o.theta_i, ThetaMidpoints(o.n_theta_o), phi_o);
}

DirectionPairs Holed(const SamplingOptions& o) {
  const DirectionPairs all = GonioGrid(o);
  std::vector<Eigen::Index> keep;
  const double cos_hole = std::cos(o.hole_radius);
  for (Eigen::Index s = 0; s < all.size(); ++s) {
    if (all.theta_i[s] > o.max_theta || all.theta_o[s] > o.max_theta) continue;
    // angle(u_o, u_i) < hole_radius  <=>  u_o . u_i > cos(hole_radius)
    if (hsh::ToCartesian(all.out(s)).dot(hsh::ToCartesian(all.in(s))) > cos_hole) continue;
    keep.push_back(s);
  }
  if (keep.empty()) throw hsh::Error("holed sampling: the holes leave no direction pair");
  DirectionPairs x(static_cast<Eigen::Index>(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) x.set(k, all.in(keep[k]), all.out(keep[k]));
  return x;
}

template <typename Draw>
DirectionPairs RandomPairs(const SamplingOptions& o, Draw draw) {
  Rng rng(o.seed);
  DirectionPairs x(o.count);
  for (int s = 0; s < o.count; ++s) {
    const Direction in = draw(rng);
    x.set(s, in, draw(rng));
  }
  return x;
}

DirectionPairs FewIncidence(const SamplingOptions& o) {
  Rng rng(o.seed);
  DirectionPairs x(o.count);
  const int n = static_cast<int>(o.few_theta_i.size());
  Eigen::Index s = 0;
  for (int k = 0; k < n; ++k) {
    const int per = o.count / n + (k < o.count % n ? 1 : 0);
    for (int j = 0; j < per; ++j) x.set(s++, {o.few_theta_i[k], 0.0}, UniformHemisphere(rng));
  }
  return x;
}

// A direction offset from `centre` by an isotropic Gaussian of angular std
// `radius` in its tangent plane, mirrored above the horizon if needed.
Direction Perturb(const Direction& centre, double radius, Rng& rng) {
  const Eigen::Vector3d c = hsh::ToCartesian(centre);
  // Tangent basis (e_theta, e_phi) of the centre direction.
  const Eigen::Vector3d e_t(std::cos(centre.theta) * std::cos(centre.phi),
                            std::cos(centre.theta) * std::sin(centre.phi), -std::sin(centre.theta));
  const Eigen::Vector3d e_p(-std::sin(centre.phi), std::cos(centre.phi), 0.0);
  const double a = radius * rng.Normal(), b = radius * rng.Normal();
  Eigen::Vector3d v = (c + a * e_t + b * e_p).normalized();
  v.z() = std::abs(v.z());
  return hsh::FromCartesian(v);
}

DirectionPairs Scattered(const SamplingOptions& o) {
  Rng rng(o.seed);
  std::vector<std::pair<Direction, Direction>> centres(o.n_clusters);
  for (auto& c : centres) {
    c.first = UniformHemisphere(rng);
    c.second = UniformHemisphere(rng);
  }
  DirectionPairs x(o.count);
  for (int s = 0; s < o.count; ++s) {
    const auto& c = centres[rng.Index(centres.size())];
    const Direction in = Perturb(c.first, o.cluster_radius, rng);
    x.set(s, in, Perturb(c.second, o.cluster_radius, rng));
  }
  return x;
}

bool Fail(std::string* why, const std::string& what) {
  if (why) *why = what;
  return false;
}

bool ValidAngles(const std::vector<double>& list, const char* name, std::string* why) {
  if (list.empty()) return Fail(why, std::string(name) + " must not be empty");
  for (double t : list)
    if (!(t >= 0 && t <= kPi / 2))
      return Fail(why, std::string(name) + " must lie in [0, 90] degrees (got " +
                           std::to_string(t * 180 / kPi) + " degrees)");
  return true;
}

}  // namespace

double Rng::Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

double Rng::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double r = std::sqrt(-2 * std::log(1 - Uniform()));  // 1 - u in (0, 1]
  const double a = 2 * kPi * Uniform();
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

std::uint64_t Rng::Index(std::uint64_t n) {
  HSH_CHECK(n >= 1, "Rng::Index needs n >= 1");
  return std::min<std::uint64_t>(static_cast<std::uint64_t>(Uniform() * static_cast<double>(n)),
                                 n - 1);
}

std::string ToString(Sampling sampling) {
  return internal::EnumToString(kSamplings, sampling, "sampling");
}

Sampling SamplingFromString(const std::string& name) {
  return internal::EnumFromString(kSamplings, name, "sampling");
}

std::vector<Sampling> AllSamplings() { return internal::AllEnumValues(kSamplings); }

bool UsesCount(Sampling sampling) {
  return sampling == Sampling::kUniform || sampling == Sampling::kCosine ||
         sampling == Sampling::kFewIncidence || sampling == Sampling::kScattered;
}

bool SamplingOptions::IsValid(Sampling sampling, std::string* why) const {
  if (UsesCount(sampling) && count < 1)
    return Fail(why, "the number of samples must be >= 1 (got " + std::to_string(count) + ")");
  switch (sampling) {
    case Sampling::kUniform:
    case Sampling::kCosine:
      return true;
    case Sampling::kFewIncidence:
      return ValidAngles(few_theta_i, "the few-incidence theta_i list", why);
    case Sampling::kScattered:
      if (n_clusters < 1) return Fail(why, "the number of clusters must be >= 1");
      if (!(cluster_radius > 0 && std::isfinite(cluster_radius)))
        return Fail(why, "the cluster radius must be > 0");
      return true;
    case Sampling::kHoled:
      if (!(max_theta > 0 && max_theta <= kPi / 2))
        return Fail(why, "the maximum theta must lie in (0, 90] degrees");
      if (!(hole_radius >= 0 && hole_radius <= kPi))
        return Fail(why, "the hole radius must lie in [0, 180] degrees");
      [[fallthrough]];
    case Sampling::kGonio:
    case Sampling::kInPlane:
      if (n_theta_o < 1) return Fail(why, "the number of theta_o values must be >= 1");
      if (sampling != Sampling::kInPlane && n_phi_o < 1)
        return Fail(why, "the number of phi_o values must be >= 1");
      return ValidAngles(theta_i, "the theta_i list", why);
  }
  return Fail(why, "unknown sampling");
}

hsh::DirectionPairs Sample(Sampling sampling, const SamplingOptions& o) {
  std::string why;
  if (!o.IsValid(sampling, &why)) throw hsh::Error(ToString(sampling) + " sampling: " + why);
  switch (sampling) {
    case Sampling::kUniform:
      return RandomPairs(o, UniformHemisphere);
    case Sampling::kCosine:
      return RandomPairs(o, CosineHemisphere);
    case Sampling::kGonio:
      return GonioGrid(o);
    case Sampling::kInPlane:
      return Grid(o.theta_i, ThetaMidpoints(o.n_theta_o), {0.0, kPi});
    case Sampling::kHoled:
      return Holed(o);
    case Sampling::kFewIncidence:
      return FewIncidence(o);
    case Sampling::kScattered:
      return Scattered(o);
  }
  throw hsh::PreconditionError("unknown sampling");
}

hsh::Direction UniformHemisphere(Rng& rng) {
  const double cos_t = 1 - rng.Uniform();  // uniform in (0, 1]
  return {std::acos(cos_t), Azimuth(rng.Uniform())};
}

hsh::Direction CosineHemisphere(Rng& rng) {
  // sin^2 t uniform in [0, 1): P(t' < t) = sin^2 t for density cos t / pi.
  const double sin_t = std::sqrt(rng.Uniform());
  return {std::asin(sin_t), Azimuth(rng.Uniform())};
}

}  // namespace hshfit
