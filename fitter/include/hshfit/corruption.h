// Noise and corruption models for validating fits, all reproducible by a
// seed (random numbers from hshfit::Rng, sampling.h). Norms ||.|| are the
// Euclidean norms over the sample set (unweighted sums over samples).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hsh/direction.h"
#include "hshfit/measurements.h"

namespace hshfit {

// Relative Gaussian noise: v[s] *= 1 + sigma_rel * z_s, z_s ~ N(0, 1)
// independent (Rng::Normal in sample order). sigma_rel >= 0; values may turn
// negative when sigma_rel is large (they are not clipped).
void AddRelativeNoise(Eigen::VectorXd* values, double sigma_rel, std::uint64_t seed);
// The same noise on every channel of m.value (channel-major draw order).
void AddRelativeNoise(Measurements* m, double sigma_rel, std::uint64_t seed);

// Outliers: exactly round(fraction * S) distinct samples, chosen uniformly
// (partial Fisher-Yates), are multiplied by `factor` (so an outlier is
// factor times its value: factor 10 is a gross outlier, 0 a dropout).
// fraction in [0, 1], factor >= 0. Returns the chosen sample indices in
// increasing order.
std::vector<Eigen::Index> AddOutliers(Eigen::VectorXd* values, double fraction, double factor,
                                      std::uint64_t seed);
// The same samples (all channels) of m.value.
std::vector<Eigen::Index> AddOutliers(Measurements* m, double fraction, double factor,
                                      std::uint64_t seed);

// Non-reciprocal perturbation of a known size. With f the values of a
// reciprocal BRDF at `pairs` and the antisymmetric direction
//   g(u_i, u_o) = f(u_i, u_o) (cos t_i - cos t_o)   [g(b, a) = -g(a, b)],
// returns f' = f + c g, with c >= 0 chosen so that over the sample set
//   violation_l2 := ||f'_anti|| / ||f'|| = eps  exactly,
// where f'_anti(a, b) = (f'(a, b) - f'(b, a)) / 2 = c g(a, b) (f' extended to
// swapped geometry by the same formula). c solves
// c^2 ||g||^2 = eps^2 ||f + c g||^2 (the positive root). Note |c g| <= c f, so
// f' stays >= 0 when c <= 1. eps in [0, 1); throws hsh::Error when eps > 0
// and g vanishes on the sample set (e.g. only t_i = t_o pairs). *scale, if
// given, receives c.
Eigen::VectorXd AddNonReciprocity(const Eigen::VectorXd& f, const hsh::DirectionPairs& pairs,
                                  double eps, double* scale = nullptr);
// The antisymmetric direction g above.
Eigen::VectorXd AntisymmetricDirection(const Eigen::VectorXd& f, const hsh::DirectionPairs& pairs);

// The cosine-factor mix-up: v[s] *= cos theta_o[s] (a BRDF-times-cosine
// quantity labelled as a BRDF). The Measurements form leaves m->quantity
// unchanged on purpose: that is the mix-up a fitter should detect.
void ApplyCosineMixup(Eigen::VectorXd* values, const hsh::DirectionPairs& pairs);
void ApplyCosineMixup(Measurements* m);

}  // namespace hshfit
