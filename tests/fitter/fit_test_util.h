// Shared helpers of the fitter tests: uniform random direction pairs and
// data generated from known coefficients.
#pragma once

#include <cmath>
#include <random>

#include "hsh/basis.h"
#include "hshfit/measurements.h"

namespace hshfit::testing {

// Uniform in solid angle on each hemisphere: cos theta ~ U(0, 1).
inline hsh::DirectionPairs UniformPairs(Eigen::Index n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  hsh::DirectionPairs x(n);
  for (Eigen::Index s = 0; s < n; ++s) {
    x.set(s, {std::acos(u(rng)), 2 * hsh::kPi * u(rng)}, {std::acos(u(rng)), 2 * hsh::kPi * u(rng)});
  }
  return x;
}

inline Measurements FromCoefficients(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                     const Eigen::MatrixXd& coefficients) {
  Measurements m;
  m.x = x;
  m.value = basis.Evaluate(x) * coefficients;
  for (Eigen::Index c = 0; c < coefficients.cols(); ++c) m.channels.push_back("c" + std::to_string(c));
  return m;
}

}  // namespace hshfit::testing
