// CrossValidatedResiduals (fitter/src/fit/held_out_residuals.cpp): every
// held-out residual and leverage equals that of an explicit refit on the
// other folds (Fit, its covariance); folds by incidence on incidence planes,
// random on scattered pairs.
#include "internal/held_out_residuals.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fit_test_util.h"
#include "hsh/basis.h"
#include "hshfit/model_evaluation.h"

namespace hshfit::internal {
namespace {

// Gonioreflectometer-like pairs: `n_inc` incidences (theta_i 0, 12, 24, ...
// degrees, phi_i 0), each with `per` outgoing directions uniform on the
// hemisphere; values from an order-3 isotropic-HSH model plus 2 % noise.
Measurements OnIncidencePlanes(int n_inc, Eigen::Index per, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> z(0.0, 1.0);
  hsh::DirectionPairs x(n_inc * per);
  for (int k = 0; k < n_inc; ++k)
    for (Eigen::Index j = 0; j < per; ++j)
      x.set(k * per + j, {k * 12.0 * hsh::kPi / 180, 0.0}, {std::acos(u(rng)), 2 * hsh::kPi * u(rng)});
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 3);
  Eigen::VectorXd c = Eigen::VectorXd::Zero(basis->size());
  c[0] = 2 * hsh::kPi * 0.5;
  for (int k = 1; k < basis->size(); ++k) c[k] = 0.1 * z(rng);
  Measurements m = testing::FromCoefficients(*basis, x, c);
  for (Eigen::Index s = 0; s < m.size(); ++s) m.value(s, 0) += 0.02 * z(rng);
  return m;
}

FitOptions Order3(Target target) {
  FitOptions o;
  o.order = 3;
  o.target = target;
  o.physical_checks = false;
  o.nonreciprocal_check = false;
  return o;
}

// Residual and leverage of each sample against Fit on the other folds.
void ExpectMatchesRefits(const Measurements& m, const FitOptions& o) {
  const FitReport full = Fit(m, o);
  const HeldOutResiduals held = CrossValidatedResiduals(m, o, full.model);
  ASSERT_TRUE(held.why_not.empty()) << held.why_not;
  ASSERT_EQ(held.residual.rows(), m.size());
  const bool coscos = o.target == Target::kBrdfCosCos;
  const Eigen::VectorXd y = coscos ? Eigen::VectorXd(m.value.col(0).cwiseProduct(CosCos(m.x))) : m.value.col(0);
  double worst_r = 0, worst_h = 0;
  for (int f = 0; f < held.n_folds; ++f) {
    std::vector<Eigen::Index> train, test;
    for (Eigen::Index s = 0; s < m.size(); ++s) (held.fold[s] == f ? test : train).push_back(s);
    const FitReport refit = Fit(m.Rows(train), o);
    const Measurements out = m.Rows(test);
    Eigen::VectorXd yhat = PredictBrdf(refit.model, out.x).col(0);
    if (coscos) yhat = yhat.cwiseProduct(CosCos(out.x));
    const Eigen::MatrixXd A = ModelDesignMatrix(refit.model, out.x);
    const Eigen::VectorXd h = ((A * refit.model.covariance).cwiseProduct(A)).rowwise().sum();
    for (std::size_t r = 0; r < test.size(); ++r) {
      const Eigen::Index s = test[r];
      worst_r = std::max(worst_r, std::abs(held.residual(s, 0) - (y[s] - yhat[Eigen::Index(r)])));
      worst_h = std::max(worst_h, std::abs(held.leverage[s] - h[Eigen::Index(r)]) / h[Eigen::Index(r)]);
    }
  }
  // The same least squares solved two ways (eigen-decomposition of the fold
  // normal equations vs the fit's Cholesky): ~cond eps, cond ~ 1e2 here.
  EXPECT_LT(worst_r, 1e-10);
  EXPECT_LT(worst_h, 1e-8);
}

TEST(HeldOutResiduals, IncidencePlanesAreHeldOutOneIncidenceAtATime) {
  const Measurements m = OnIncidencePlanes(6, 300, 1);
  const FitOptions o = Order3(Target::kBrdf);
  const HeldOutResiduals held = CrossValidatedResiduals(m, o, Fit(m, o).model);
  EXPECT_EQ(held.n_folds, 6);
  EXPECT_EQ(held.folds, "6 incidence folds");
  for (Eigen::Index s = 0; s < m.size(); ++s) EXPECT_EQ(held.fold[s], held.fold[(s / 300) * 300]) << s;
  ExpectMatchesRefits(m, o);
}

TEST(HeldOutResiduals, ScatteredPairsGetRandomFoldsAndMatchRefits) {
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 3);
  Measurements m = OnIncidencePlanes(6, 300, 2);
  m.x = testing::UniformPairs(m.size(), 3);  // every sample its own incidence
  for (const Target t : {Target::kBrdf, Target::kBrdfCosCos}) {
    const FitOptions o = Order3(t);
    const HeldOutResiduals held = CrossValidatedResiduals(m, o, Fit(m, o).model);
    EXPECT_EQ(held.folds, std::to_string(kFolds) + " random folds");
    ExpectMatchesRefits(m, o);
  }
}

// A pruned model (some functions of its order dropped: its residuals are
// computed with the subset basis made once, not the model's per block) and
// more samples than one design block holds (20 000 > 16 384 rows).
TEST(HeldOutResiduals, PrunedModelsAndSeveralBlocksMatchRefits) {
  Measurements m = OnIncidencePlanes(4, 5000, 4);
  m.x = testing::UniformPairs(m.size(), 5);
  FitOptions o = Order3(Target::kBrdf);
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 3);
  for (int j = 0; j < basis->size(); ++j)
    if (j % 3 != 1) o.columns.push_back(basis->index()[j]);  // drop every third function
  const Model model = Fit(m, o).model;
  ASSERT_EQ(model.n_coefficients(), static_cast<int>(o.columns.size()));
  ASSERT_LT(model.n_coefficients(), basis->size());
  ExpectMatchesRefits(m, o);
}

}  // namespace
}  // namespace hshfit::internal
