// Fitting a texel set texel by texel: each texel's model is the single fit
// of its samples, ranges join to the whole, and failures are per texel.
#include "hshfit/texel_fit.h"

#include <gtest/gtest.h>

#include "fit_test_util.h"
#include "hsh/error.h"
#include "hshfit/measurement_file.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

using testing::BitEqual;
using testing::ExpectError;
using testing::FromCoefficients;
using testing::ScratchDir;
using testing::UniformPairs;

constexpr int kOrder = 3;

FitOptions Options() {
  FitOptions o;
  o.family = hsh::Family::kIsotropicHsh;
  o.order = kOrder;
  o.solver.solver = Solver::kLlt;
  return o;
}

// T texels of `samples` uniform pairs each (texel `tiny` gets only 3), each
// exactly a random combination of the basis functions: texel t's truth is
// coefficients.col(t).
std::string WriteSet(const ScratchDir& dir, int texels, int samples, int tiny, Eigen::MatrixXd* coefficients) {
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, kOrder);
  *coefficients = Eigen::MatrixXd::Random(basis->size(), texels);
  coefficients->row(0).array() += 3;  // a positive constant part
  std::vector<Measurements> parts;
  for (int t = 0; t < texels; ++t)
    parts.push_back(FromCoefficients(*basis, UniformPairs(t == tiny ? 3 : samples, 100 + t), coefficients->col(t)));
  TexelLayout layout;
  const Measurements m = JoinTexels(parts, &layout);
  const std::string path = dir / "set.h5";
  WriteTexelSet(path, m, layout);
  return path;
}

TEST(TexelFit, EachTexelIsTheSingleFitOfItsSamples) {
  ScratchDir dir;
  Eigen::MatrixXd truth;
  const std::string path = WriteSet(dir, 6, 400, -1, &truth);
  const TexelLayout layout = ReadTexelLayout(path);
  const TexelModels all = FitTexels(path, layout, 0, layout.n_texels(), Options());
  ASSERT_EQ(all.n_texels(), 6);
  EXPECT_EQ(all.n_failed(), 0);
  for (Eigen::Index t = 0; t < 6; ++t) {
    const FitReport single = Fit(ReadMeasurements(path, layout.begin(t), layout.end(t)), Options());
    // The same rows and options through the same code: bit-identical.
    EXPECT_TRUE(BitEqual(all.Texel(t).coefficients, single.model.coefficients)) << "texel " << t;
    // In-span data without noise: recovered to rounding (condition ~2 here).
    EXPECT_LT((all.Texel(t).coefficients - truth.col(t)).norm() / truth.col(t).norm(), 1e-12) << "texel " << t;
    EXPECT_EQ(all.n_samples[t], 400);
    // The texel's physical checks are those of its single fit.
    ASSERT_TRUE(single.physics_checked);
    EXPECT_EQ(all.min_value[t], single.physics.min_value) << "texel " << t;
    EXPECT_EQ(all.albedo_max[t], single.physics.albedo_max) << "texel " << t;
    EXPECT_EQ(all.far_fraction[t], single.physics.far_fraction) << "texel " << t;
  }
  EXPECT_EQ(all.model.index, hsh::MakeBasis(hsh::Family::kIsotropicHsh, kOrder)->index());
  EXPECT_EQ(all.model.coefficients.size(), 0);
}

TEST(TexelFit, RangesJoinToTheWholeSet) {
  ScratchDir dir;
  Eigen::MatrixXd truth;
  const std::string path = WriteSet(dir, 7, 300, -1, &truth);
  const TexelLayout layout = ReadTexelLayout(path);
  const TexelModels whole = FitTexels(path, layout, 0, 7, Options());
  const auto split = SplitTexels(layout, 3);
  std::vector<TexelModels> parts;
  for (int r = 0; r < 3; ++r) parts.push_back(FitTexels(path, layout, split[r], split[r + 1], Options()));
  const TexelModels joined = JoinTexelModels(parts);
  EXPECT_TRUE(BitEqual(joined.coefficients, whole.coefficients));
  EXPECT_TRUE(BitEqual(joined.train_rel_rms, whole.train_rel_rms));
  EXPECT_EQ(joined.n_samples, whole.n_samples);
}

TEST(TexelFit, TexelsThatCannotBeFittedFailAlone) {
  ScratchDir dir;
  Eigen::MatrixXd truth;
  const std::string path = WriteSet(dir, 4, 300, 2, &truth);
  const TexelLayout layout = ReadTexelLayout(path);
  const TexelModels all = FitTexels(path, layout, 0, 4, Options());
  EXPECT_EQ(all.n_failed(), 1);
  EXPECT_EQ(all.ok[2], 0);
  EXPECT_NE(all.errors[2].find(path + ": texel 2 (rows 600..603)"), std::string::npos) << all.errors[2];
  EXPECT_TRUE(std::isnan(all.coefficients(2, 0)));
  for (Eigen::Index t : {0, 1, 3})
    EXPECT_LT((all.Texel(t).coefficients - truth.col(t)).norm() / truth.col(t).norm(), 1e-12) << "texel " << t;

  // An unobserved texel (no rows) fails with its own message.
  TexelLayout holes = layout;
  holes.offsets.insert(holes.offsets.begin() + 1, holes.offsets[1]);  // texel 1 is now empty
  const TexelModels with_hole = FitTexels(path, holes, 0, holes.n_texels(), Options());
  EXPECT_EQ(with_hole.ok[1], 0);
  EXPECT_NE(with_hole.errors[1].find("no samples"), std::string::npos) << with_hole.errors[1];
}

TEST(TexelFit, BadRangeOrOptionsAreOneErrorNotFailedTexels) {
  ScratchDir dir;
  Eigen::MatrixXd truth;
  const std::string path = WriteSet(dir, 3, 200, -1, &truth);
  const TexelLayout layout = ReadTexelLayout(path);
  EXPECT_EQ(FitTexels(path, layout, 0, 3, Options()).n_failed(), 0);  // the valid call fits every texel
  ExpectError([&] { FitTexels(path, layout, 2, 1, Options()); }, {"FitTexels: texel range [2, 1)", path}, "range");
  ExpectError([&] { FitTexels(path, layout, 0, 4, Options()); }, {"not inside [0, 3]"}, "end");
  FitOptions bad = Options();
  bad.lambda = -1;
  ExpectError([&] { FitTexels(path, layout, 0, 3, bad); }, {"FitTexels: fit options", "lambda"}, "options");
}

TEST(TexelFit, AProgrammingErrorIsNotCaughtAsAFailedTexel) {
  // A bug inside a texel's fit (here: the progress callback throws a
  // PreconditionError, as a violated HSH_CHECK would) propagates, while a data
  // error (hsh::Error) fails that texel alone.
  ScratchDir dir;
  Eigen::MatrixXd truth;
  const std::string path = WriteSet(dir, 3, 200, -1, &truth);
  const TexelLayout layout = ReadTexelLayout(path);
  FitOptions o = Options();
  o.progress = [](const std::string&, double) { throw hsh::PreconditionError("a bug"); };
  EXPECT_THROW(FitTexels(path, layout, 0, 3, o), hsh::PreconditionError);
  o.progress = [](const std::string&, double) { throw hsh::Error("bad data"); };
  const TexelModels failed = FitTexels(path, layout, 0, 3, o);
  EXPECT_EQ(failed.n_failed(), 3);
  EXPECT_NE(failed.errors[0].find("bad data"), std::string::npos) << failed.errors[0];
}

TEST(TexelFit, OneChannelOfMany) {
  ScratchDir dir;
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, kOrder);
  Eigen::MatrixXd c = Eigen::MatrixXd::Random(basis->size(), 2);
  TexelLayout layout;
  const Measurements m = JoinTexels({FromCoefficients(*basis, UniformPairs(200, 1), c),
                                     FromCoefficients(*basis, UniformPairs(200, 2), c)},
                                    &layout);
  WriteTexelSet(dir / "two.h5", m, layout);
  const TexelModels one = FitTexels(dir / "two.h5", layout, 0, 2, Options(), "c1");
  EXPECT_EQ(one.model.channels, std::vector<std::string>{"c1"});
  EXPECT_LT((one.Texel(1).coefficients - c.col(1)).norm() / c.col(1).norm(), 1e-12);
  ExpectError([&] { FitTexels(dir / "two.h5", layout, 0, 2, Options(), "nope"); }, {"nope"});
}

}  // namespace
}  // namespace hshfit
