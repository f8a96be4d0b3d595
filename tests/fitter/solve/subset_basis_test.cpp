// A basis restricted to some of its functions, and models of such subsets
// (pruned models): evaluation, model file round trip, prediction.
#include "hshfit/subset_basis.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "hsh/error.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/model_file.h"
#include "hshfit/sampling.h"

namespace hshfit {
namespace {

hsh::DirectionPairs Pairs(int n) {
  SamplingOptions so;
  so.count = n;
  so.seed = 9;
  return Sample(Sampling::kUniform, so);
}

TEST(SubsetBasis, EvaluatesTheKeptColumnsOfTheFullBasisInItsOrder) {
  const auto full = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 3);
  // Listed out of order: the subset keeps the full basis' order.
  const std::vector<hsh::BasisIndex> keep = {full->index()[7], full->index()[0], full->index()[12]};
  const SubsetBasis sub(hsh::MakeBasis(hsh::Family::kIsotropicHsh, 3), keep);
  ASSERT_EQ(sub.size(), 3);
  EXPECT_EQ(sub.columns(), (std::vector<int>{0, 7, 12}));
  EXPECT_EQ(sub.index()[1], full->index()[7]);
  const hsh::DirectionPairs x = Pairs(50);
  const Eigen::MatrixXd a = full->Evaluate(x), b = sub.Evaluate(x);
  // The same kernel evaluates both: bit-equal columns.
  for (int j = 0; j < 3; ++j) EXPECT_EQ((b.col(j) - a.col(sub.columns()[j])).cwiseAbs().maxCoeff(), 0.0);
  // size_at_order counts the kept functions of order <= n.
  EXPECT_EQ(sub.size_at_order(0), 1);
  EXPECT_EQ(sub.size_at_order(3), 3);
}

TEST(SubsetBasis, RejectsUnknownRepeatedOrNoFunctions) {
  EXPECT_THROW(MakeSubsetBasis(hsh::Family::kIsotropicHsh, 2, {{5, 0, 5, 0}}), hsh::Error);
  EXPECT_THROW(MakeSubsetBasis(hsh::Family::kIsotropicHsh, 2, {{0, 0, 0, 0}, {0, 0, 0, 0}}), hsh::Error);
  EXPECT_THROW(MakeSubsetBasis(hsh::Family::kIsotropicHsh, 2, {}), hsh::Error);
}

TEST(SubsetBasis, PrunedModelRoundTripsThroughTheModelFileAndPredicts) {
  const auto full = hsh::MakeBasis(hsh::Family::kHelmholtzHsh, 2);
  Model m;
  m.family = hsh::Family::kHelmholtzHsh;
  m.order = 2;
  m.target = Target::kBrdfCosCos;
  for (int j : {0, 3, 11, 40}) m.index.push_back(full->index()[j]);
  m.coefficients.resize(4, 1);
  m.coefficients << 0.3, -0.1, 0.05, 0.02;
  m.channels = {"value"};
  const std::string path = (std::filesystem::temp_directory_path() / "hshfit-subset-model.h5").string();
  WriteModel(path, m);
  const Model r = ReadModel(path);
  std::filesystem::remove(path);
  ASSERT_EQ(r.n_coefficients(), 4);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(r.index[k], m.index[k]);
  EXPECT_EQ(r.coefficients, m.coefficients);
  const hsh::DirectionPairs x = Pairs(200);
  // Streamed prediction (zeros for the dropped functions) against the
  // subset design: the same sums in a different order, so equal to rounding
  // (1e-14 of values of order 1).
  const Eigen::VectorXd direct = CosCos(x).cwiseInverse().asDiagonal() * (ModelDesignMatrix(r, x) * r.coefficients);
  EXPECT_LT((PredictBrdf(r, x).col(0) - direct).cwiseAbs().maxCoeff(), 1e-14 * direct.cwiseAbs().maxCoeff());
}

}  // namespace
}  // namespace hshfit
