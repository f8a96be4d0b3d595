#include "hshfit/corruption.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "hsh/error.h"
#include "hshfit/sampling.h"

namespace hshfit {
namespace {

void RelativeNoise(double* v, Eigen::Index n, double sigma_rel, Rng& rng) {
  for (Eigen::Index s = 0; s < n; ++s) v[s] *= 1 + sigma_rel * rng.Normal();
}

// round(fraction * n) distinct indices, uniform, increasing.
std::vector<Eigen::Index> ChooseOutliers(Eigen::Index n, double fraction, std::uint64_t seed) {
  HSH_CHECK(fraction >= 0 && fraction <= 1, "outlier fraction must be in [0, 1]");
  const auto k = static_cast<Eigen::Index>(std::llround(fraction * static_cast<double>(n)));
  std::vector<Eigen::Index> perm(n);
  std::iota(perm.begin(), perm.end(), Eigen::Index{0});
  Rng rng(seed);
  for (Eigen::Index j = 0; j < k; ++j) {
    const auto r = j + static_cast<Eigen::Index>(rng.Index(static_cast<std::uint64_t>(n - j)));
    std::swap(perm[j], perm[r]);
  }
  perm.resize(k);
  std::sort(perm.begin(), perm.end());
  return perm;
}

}  // namespace

void AddRelativeNoise(Eigen::VectorXd* values, double sigma_rel, std::uint64_t seed) {
  HSH_CHECK(sigma_rel >= 0 && std::isfinite(sigma_rel), "noise must be finite and >= 0");
  Rng rng(seed);
  RelativeNoise(values->data(), values->size(), sigma_rel, rng);
}

void AddRelativeNoise(Measurements* m, double sigma_rel, std::uint64_t seed) {
  HSH_CHECK(sigma_rel >= 0 && std::isfinite(sigma_rel), "noise must be finite and >= 0");
  Rng rng(seed);
  for (Eigen::Index c = 0; c < m->value.cols(); ++c)
    RelativeNoise(m->value.col(c).data(), m->value.rows(), sigma_rel, rng);
}

std::vector<Eigen::Index> AddOutliers(Eigen::VectorXd* values, double fraction, double factor,
                                      std::uint64_t seed) {
  HSH_CHECK(factor >= 0 && std::isfinite(factor), "outlier factor must be finite and >= 0");
  const auto rows = ChooseOutliers(values->size(), fraction, seed);
  for (Eigen::Index s : rows) (*values)[s] *= factor;
  return rows;
}

std::vector<Eigen::Index> AddOutliers(Measurements* m, double fraction, double factor,
                                      std::uint64_t seed) {
  HSH_CHECK(factor >= 0 && std::isfinite(factor), "outlier factor must be finite and >= 0");
  const auto rows = ChooseOutliers(m->value.rows(), fraction, seed);
  for (Eigen::Index s : rows) m->value.row(s) *= factor;
  return rows;
}

Eigen::VectorXd AntisymmetricDirection(const Eigen::VectorXd& f, const hsh::DirectionPairs& pairs) {
  HSH_CHECK(f.size() == pairs.size(), "one value per direction pair");
  return f.array() * (pairs.theta_i.array().cos() - pairs.theta_o.array().cos());
}

Eigen::VectorXd AddNonReciprocity(const Eigen::VectorXd& f, const hsh::DirectionPairs& pairs,
                                  double eps, double* scale) {
  HSH_CHECK(eps >= 0 && eps < 1, "non-reciprocity eps must be in [0, 1)");
  const Eigen::VectorXd g = AntisymmetricDirection(f, pairs);
  double c = 0;
  if (eps > 0) {
    const double gg = g.squaredNorm(), fg = f.dot(g), ff = f.squaredNorm();
    if (!(gg > 0))
      throw hsh::Error(
          "non-reciprocal perturbation: f (cos t_i - cos t_o) vanishes on every sample, so no "
          "antisymmetric part can be injected");
    // a c^2 + b c + q = 0 with a = gg (1 - eps^2) > 0, b = -2 eps^2 fg,
    // q = -eps^2 ff <= 0: the positive root, in the form without cancellation.
    const double a = gg * (1 - eps * eps), b = -2 * eps * eps * fg, q = -eps * eps * ff;
    const double root = std::sqrt(b * b - 4 * a * q);
    c = b <= 0 ? (-b + root) / (2 * a) : -2 * q / (b + root);
  }
  if (scale) *scale = c;
  return f + c * g;
}

void ApplyCosineMixup(Eigen::VectorXd* values, const hsh::DirectionPairs& pairs) {
  HSH_CHECK(values->size() == pairs.size(), "one value per direction pair");
  values->array() *= pairs.theta_o.array().cos();
}

void ApplyCosineMixup(Measurements* m) {
  for (Eigen::Index c = 0; c < m->value.cols(); ++c)
    m->value.col(c).array() *= m->x.theta_o.array().cos();
}

}  // namespace hshfit
