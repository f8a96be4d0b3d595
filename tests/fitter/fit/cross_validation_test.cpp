// Incidence groups: the hashed grouping assigns every sample the group the
// plain first-match scan over the centres gives.
#include "hshfit/cross_validation.h"

#include <gtest/gtest.h>

#include <random>

#include "hsh/direction.h"

namespace hshfit {
namespace {

// The definition: the first centre (a group's first sample) within
// `tolerance`, else a new group.
std::vector<int> FirstMatchGroups(const hsh::DirectionPairs& x, bool isotropic, double tolerance, int* n) {
  std::vector<Eigen::Vector3d> centres;
  std::vector<int> group(x.size());
  for (Eigen::Index s = 0; s < x.size(); ++s) {
    const Eigen::Vector3d v = hsh::ToCartesian(isotropic ? hsh::Direction{x.theta_i[s], 0.0} : x.in(s));
    int g = -1;
    for (size_t k = 0; k < centres.size() && g < 0; ++k)
      if ((centres[k] - v).norm() <= tolerance) g = static_cast<int>(k);
    if (g < 0) {
      g = static_cast<int>(centres.size());
      centres.push_back(v);
    }
    group[s] = g;
  }
  *n = static_cast<int>(centres.size());
  return group;
}

TEST(IncidenceGroups, HashedGroupingIsTheFirstMatchScan) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (double tolerance : {1e-3, 2e-2}) {
    // 40 incidences, each repeated with jitter of up to 1.5 tolerances (so
    // groups touch and chains form), plus scattered singletons.
    std::vector<hsh::Direction> base;
    for (int k = 0; k < 40; ++k) base.push_back({1.5 * u(rng), 2 * hsh::kPi * u(rng)});
    const int S = 4000;
    hsh::DirectionPairs x(S);
    for (int s = 0; s < S; ++s) {
      hsh::Direction in = s % 5 == 0 ? hsh::Direction{1.5 * u(rng), 2 * hsh::kPi * u(rng)} : base[s % 40];
      if (s % 5 != 0) {
        in.theta += 1.5 * tolerance * (u(rng) - 0.5);
        in.phi += 1.5 * tolerance * (u(rng) - 0.5);
      }
      x.set(s, in, {0.3, 0.1});
    }
    for (bool isotropic : {false, true}) {
      int n_hashed = 0, n_scan = 0;
      const std::vector<int> hashed = IncidenceGroups(x, isotropic, &n_hashed, tolerance);
      const std::vector<int> scan = FirstMatchGroups(x, isotropic, tolerance, &n_scan);
      EXPECT_EQ(n_hashed, n_scan) << "tolerance " << tolerance << " isotropic " << isotropic;
      EXPECT_EQ(hashed, scan) << "tolerance " << tolerance << " isotropic " << isotropic;
      EXPECT_GT(n_scan, 40);  // the jitter and the singletons made more groups than incidences
      EXPECT_LT(n_scan, S);
    }
  }
}

}  // namespace
}  // namespace hshfit
