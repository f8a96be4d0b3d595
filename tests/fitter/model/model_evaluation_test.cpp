// The Predict functions check the model and the directions they are given
// (library entry points): hsh::Error naming the function and the Model field.
#include "hshfit/model_evaluation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fit_test_util.h"
#include "hsh/angles.h"
#include "hsh/basis.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

Model Linear() {
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 2);
  Model m;
  m.family = hsh::Family::kIsotropicHsh;
  m.order = 2;
  m.index = basis->index();
  m.coefficients = Eigen::MatrixXd::Ones(basis->size(), 1);
  m.channels = {"value"};
  return m;
}

TEST(ModelEvaluation, PredictEqualsTheBasisCombination) {
  const Model m = Linear();
  const hsh::DirectionPairs x = testing::UniformPairs(50, 3);
  const Eigen::MatrixXd f = PredictBrdf(m, x);
  const Eigen::MatrixXd ref = hsh::MakeBasis(m.family, m.order)->Evaluate(x) * m.coefficients;
  // Two evaluations of the same sums in different order: ~1e-15 relative.
  EXPECT_LT((f - ref).norm() / ref.norm(), 1e-13);
}

// The target factors (model.h): PredictBrdf divides the fitted quantity by
// them; brdf-coscos-soft is brdf-coscos away from the horizon and finite at it.
TEST(ModelEvaluation, TargetFactors) {
  hsh::DirectionPairs x(3);
  x.set(0, {0.3, 0.1}, {1.2, 2.0});
  x.set(1, {80 * hsh::kDegree, 0.0}, {80 * hsh::kDegree, 1.0});
  x.set(2, {90 * hsh::kDegree, 0.0}, {90 * hsh::kDegree, 1.0});
  EXPECT_EQ(TargetFactor(x, Target::kBrdf), Eigen::VectorXd::Ones(3));
  EXPECT_EQ(TargetFactor(x, Target::kBrdfCosCos), CosCos(x));
  const Eigen::VectorXd k = TargetFactor(x, Target::kBrdfCosCosSoft);
  const double e2 = kSoftCosEps * kSoftCosEps;
  // The definition, to rounding (a few ulps of the same expression).
  EXPECT_NEAR(k[0], std::sqrt(std::pow(std::cos(0.3), 2) + e2) * std::sqrt(std::pow(std::cos(1.2), 2) + e2), 1e-15);
  // At 80 degrees c / cos = sqrt(1 + (eps / cos 80)^2) = 1.0066 per direction.
  EXPECT_NEAR(k[1] / CosCos(x)[1], 1.0066 * 1.0066, 1e-4);
  EXPECT_NEAR(k[2], e2, 1e-16);  // cos 90 degrees = 6e-17 in doubles
  Model m = Linear();
  m.target = Target::kBrdfCosCosSoft;
  const Eigen::MatrixXd y = hsh::MakeBasis(m.family, m.order)->Evaluate(x) * m.coefficients;
  const Eigen::MatrixXd f = k.cwiseInverse().asDiagonal() * y;
  EXPECT_LT((PredictBrdf(m, x) - f).norm() / f.norm(), 1e-13);  // as above
}

TEST(ModelEvaluation, BadModelsAndDirectionsAreDataErrors) {
  const hsh::DirectionPairs x = testing::UniformPairs(50, 3);
  EXPECT_EQ(PredictBrdf(Linear(), x).rows(), x.size());  // the valid model predicts
  Model m = Linear();
  m.coefficients.conservativeResize(3, 1);
  testing::ExpectError([&] { PredictBrdf(m, x); }, {"PredictBrdf", "Model::coefficients is 3 x 1", "expected 10"},
                       "rows");
  m = Linear();
  m.coefficients(1, 0) = std::numeric_limits<double>::infinity();
  testing::ExpectError([&] { PredictBrdf(m, x); }, {"PredictBrdf", "not all finite"}, "finite");
  m = Linear();
  m.channels = {"a", "b"};
  testing::ExpectError([&] { PredictBrdf(m, x); }, {"2 Model::channels for 1"}, "channels");
  m = Linear();
  m.index.clear();
  testing::ExpectError([&] { ModelDesignMatrix(m, x); }, {"ModelDesignMatrix", "no functions"}, "index");
  hsh::DirectionPairs bad = x;
  bad.theta_o[9] = std::numeric_limits<double>::quiet_NaN();
  testing::ExpectError([&] { PredictBrdf(Linear(), bad); }, {"PredictBrdf", "row 9", "theta_o is not finite"},
                       "nan angle");
  bad = x;
  bad.phi_o.conservativeResize(10);
  testing::ExpectError([&] { PredictBrdf(Linear(), bad); }, {"different lengths"}, "lengths");
  m = Linear();
  m.covariance = Eigen::MatrixXd::Identity(10, 10);
  m.sigma2 = Eigen::VectorXd::Constant(1, std::numeric_limits<double>::quiet_NaN());
  testing::ExpectError([&] { PredictionStandardError(m, x); }, {"PredictionStandardError", "sigma2"}, "sigma2");
}

}  // namespace
}  // namespace hshfit
