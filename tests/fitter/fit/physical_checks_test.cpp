// Physical checks: exact values for a Lambertian model, the coverage and
// albedo against brute force on the check set, and the reuse of the
// per-basis operators (grid design, albedo operator) across models.
#include "hshfit/physical_checks.h"

#include <gtest/gtest.h>

#include "fit_test_util.h"
#include "hsh/quadrature.h"
#include "hshfit/model_evaluation.h"
#include "internal/plausibility_set.h"

namespace hshfit {
namespace {

using testing::UniformPairs;

Model ModelOf(hsh::Family family, int order, const Eigen::MatrixXd& coefficients, Target target = Target::kBrdf) {
  Model m;
  m.family = family;
  m.order = order;
  m.target = target;
  m.index = hsh::MakeBasis(family, order)->index();
  m.coefficients = coefficients;
  m.channels.assign(static_cast<size_t>(coefficients.cols()), "c");
  return m;
}

Measurements SomeData() {
  Measurements d;
  d.x = UniformPairs(300, 5);
  d.value = Eigen::MatrixXd::Constant(300, 1, 0.3);
  d.channels = {"c"};
  return d;
}

TEST(PhysicalChecks, LambertianAlbedoIsItsReflectance) {
  const double rho = 0.8;
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 2);
  hsh::DirectionPairs one(1);
  one.set(0, {0.3, 0.1}, {0.7, 2.0});
  const double b0 = basis->Evaluate(one)(0, 0);  // the constant function
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(basis->size(), 1);
  c(0, 0) = rho / hsh::kPi / b0;
  const PhysicalCheck r = CheckPhysics(ModelOf(hsh::Family::kIsotropicHsh, 2, c), SomeData());
  // Gauss-Legendre in cos theta_o integrates f cos theta_o exactly for a
  // constant f: only rounding remains.
  EXPECT_NEAR(r.albedo_max, rho, 1e-12);
  EXPECT_NEAR(r.min_value, rho / hsh::kPi, 1e-14);
  EXPECT_EQ(r.negative_fraction, 0.0);
}

// Coverage by brute force on the isotropic check set (plausibility_set.h,
// theta up to 89.9 degrees): a point is far when no sample, nor its
// Helmholtz swap, is within 15 degrees in both directions (chord distance
// in the 6-D embedding, azimuths rotated to phi_i = 0, |dphi|).
double BruteForceFarFraction(const hsh::DirectionPairs& samples) {
  auto embed = [](hsh::Direction in, hsh::Direction out) {
    out.phi = std::abs(std::remainder(out.phi - in.phi, 2 * hsh::kPi));
    in.phi = 0;
    Eigen::Matrix<double, 6, 1> v;
    v << hsh::ToCartesian(in), hsh::ToCartesian(out);
    return v;
  };
  std::vector<Eigen::Matrix<double, 6, 1>> cloud;
  for (Eigen::Index s = 0; s < samples.size(); ++s) {
    cloud.push_back(embed(samples.in(s), samples.out(s)));
    cloud.push_back(embed(samples.out(s), samples.in(s)));
  }
  const double deg = hsh::kPi / 180, chord = 2 * std::sin(7.5 * deg);
  const hsh::DirectionPairs grid = internal::PlausibilityPairs(true, internal::kCheckTopDeg);
  int far = 0, total = 0;
  for (Eigen::Index g = 0; g < grid.size(); ++g, ++total) {
    const auto p = embed(grid.in(g), grid.out(g));
    double best = 1e300;
    for (const auto& c : cloud) best = std::min(best, (p - c).squaredNorm());
    far += best > chord * chord;
  }
  return double(far) / total;
}

TEST(PhysicalChecks, FarFractionIsTheBruteForceOne) {
  // Samples at three incidences only: much of the grid is far from them.
  Measurements d = SomeData();
  for (Eigen::Index s = 0; s < d.size(); ++s) d.x.theta_i[s] = (s % 3) * 0.4;
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 3);
  const PhysicalCheck r =
      CheckPhysics(ModelOf(hsh::Family::kIsotropicHsh, 3, Eigen::MatrixXd::Ones(basis->size(), 1)), d);
  const double expected = BruteForceFarFraction(d.x);
  EXPECT_GT(expected, 0.05);  // 0.116: the swaps cover part of it
  EXPECT_LT(expected, 0.95);
  EXPECT_EQ(r.far_fraction, expected);  // a count over the same grid: exact
}

// Evaluates the checks of 9 other bases, so that the model after it is
// computed from scratch (the operators of at most 8 bases are kept).
void ForgetOperators() {
  for (int order = 0; order <= 8; ++order) {
    const auto basis = hsh::MakeBasis(hsh::Family::kZernikeIso, order);
    CheckPhysics(ModelOf(hsh::Family::kZernikeIso, order, Eigen::MatrixXd::Ones(basis->size(), 1)), SomeData());
  }
}

void ExpectSame(const PhysicalCheck& a, const PhysicalCheck& b, const std::string& what) {
  // Reused operators change only the order of the additions in f = D c:
  // relative differences of a few ulps of the largest terms.
  const double tol = 1e-13 * (1 + std::abs(a.albedo_max));
  EXPECT_NEAR(a.albedo_max, b.albedo_max, tol) << what;
  EXPECT_EQ(a.albedo_max_theta_i, b.albedo_max_theta_i) << what;
  EXPECT_NEAR(a.min_value, b.min_value, 1e-13 * (1 + std::abs(a.min_value))) << what;
  EXPECT_EQ(a.negative_fraction, b.negative_fraction) << what;
  EXPECT_EQ(a.far_fraction, b.far_fraction) << what;
  EXPECT_NEAR(a.far_max_ratio, b.far_max_ratio, 1e-13 * (1 + a.far_max_ratio)) << what;
}

// The largest albedo over the incidences the checks use
// (AlbedoIncidences), computed from PredictBrdf on the same quadrature
// (AlbedoQuadrature, azimuths relative to the incidence's): an independent
// path to the value.
double ReferenceAlbedoMax(const Model& m) {
  const bool iso = hsh::IsIsotropic(m.family);
  const auto& q = internal::AlbedoQuadrature(iso);
  const Eigen::Index nq = static_cast<Eigen::Index>(q.directions.size());
  double best = -1e300;
  for (const hsh::Direction& in : internal::AlbedoIncidences(iso)) {
    hsh::DirectionPairs x(nq);
    for (Eigen::Index j = 0; j < nq; ++j) {
      const hsh::Direction& d = q.directions[static_cast<size_t>(j)];
      x.set(j, in, {d.theta, std::fmod(in.phi + d.phi, 2 * hsh::kPi)});
    }
    const Eigen::MatrixXd f = PredictBrdf(m, x);
    for (Eigen::Index c = 0; c < f.cols(); ++c) {
      double sum = 0;
      for (Eigen::Index j = 0; j < nq; ++j)
        sum += q.weights[j] * std::cos(q.directions[static_cast<size_t>(j)].theta) * f(j, c);
      best = std::max(best, sum);
    }
  }
  return best;
}

TEST(PhysicalChecks, ReusedOperatorsGiveTheFreshResults) {
  const Measurements data = SomeData();
  for (Target target : {Target::kBrdf, Target::kBrdfCosCos, Target::kBrdfCosCosSoft}) {
    for (hsh::Family family : {hsh::Family::kIsotropicHsh, hsh::Family::kHelmholtzHsh}) {
      const int order = family == hsh::Family::kIsotropicHsh ? 5 : 2;
      const int k = hsh::MakeBasis(family, order)->size();
      const Model a = ModelOf(family, order, Eigen::MatrixXd::Random(k, 2), target);
      const Model b = ModelOf(family, order, Eigen::MatrixXd::Random(k, 1), target);
      ForgetOperators();
      const PhysicalCheck a_fresh = CheckPhysics(a, data);
      const PhysicalCheck b_reused = CheckPhysics(b, data);  // same basis: operators reused
      ForgetOperators();
      const PhysicalCheck b_fresh = CheckPhysics(b, data);
      const PhysicalCheck a_reused = CheckPhysics(a, data);
      const std::string what = hsh::ToString(family) + " " + ToString(target);
      // Same sums in another order: rounding, relative to the largest term.
      EXPECT_NEAR(a_fresh.albedo_max, ReferenceAlbedoMax(a), 1e-12 * (1 + std::abs(a_fresh.albedo_max))) << what;
      EXPECT_NEAR(b_reused.albedo_max, ReferenceAlbedoMax(b), 1e-12 * (1 + std::abs(b_reused.albedo_max))) << what;
      ExpectSame(a_fresh, a_reused, what + " model a");
      ExpectSame(b_fresh, b_reused, what + " model b");
      // and the two models differ, so a reuse with the wrong coefficients would show
      EXPECT_NE(a_fresh.albedo_max, b_fresh.albedo_max) << what;
    }
  }
}

}  // namespace
}  // namespace hshfit
