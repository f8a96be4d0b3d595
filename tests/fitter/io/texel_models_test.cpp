// The texel-models file: round trip, one texel as a model, joining slices,
// and malformed files.
#include "hshfit/texel_models.h"

#include <gtest/gtest.h>

#include <limits>

#include "internal/hdf5_util.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

using testing::BitEqual;
using testing::ExpectError;
using testing::ScratchDir;

// T texels of an isotropic-hsh order 2 basis, 2 channels; texel 1 failed.
TexelModels Sample(Eigen::Index texels, Eigen::Index first = 0) {
  TexelModels t;
  t.model.family = hsh::Family::kIsotropicHsh;
  t.model.order = 2;
  t.model.index = hsh::MakeBasis(t.model.family, t.model.order)->index();
  t.model.channels = {"R", "G"};
  t.model.solver = "llt";
  t.model.strings["command_line"] = "test";
  const Eigen::Index kc = t.model.n_coefficients() * 2;
  t.first_texel = first;
  t.coefficients = Eigen::MatrixXd::Random(texels, kc);
  t.ok = Eigen::VectorXi::Ones(texels);
  t.n_samples = Eigen::VectorXi::LinSpaced(texels, 10, 10 + static_cast<int>(texels) - 1);
  t.lambda = Eigen::VectorXd::Constant(texels, 1e-6);
  t.train_rms = Eigen::MatrixXd::Random(texels, 2).cwiseAbs();
  t.train_rel_rms = Eigen::MatrixXd::Random(texels, 2).cwiseAbs();
  t.min_value = Eigen::VectorXd::Random(texels);
  t.albedo_max = Eigen::VectorXd::Random(texels).cwiseAbs();
  t.far_fraction = Eigen::VectorXd::Constant(texels, std::numeric_limits<double>::quiet_NaN());
  t.errors.assign(static_cast<size_t>(texels), "");
  t.width = 0;
  if (texels > 1) {
    t.ok[1] = 0;
    t.coefficients.row(1).setConstant(std::numeric_limits<double>::quiet_NaN());
    t.errors[1] = "too few samples";
  }
  return t;
}

TEST(TexelModels, RoundTripIsBitIdentical) {
  ScratchDir dir;
  TexelModels t = Sample(4);
  t.width = 2;
  WriteTexelModels(dir / "t.h5", t);
  const TexelModels back = ReadTexelModels(dir / "t.h5");
  EXPECT_EQ(back.n_texels(), 4);
  EXPECT_EQ(back.n_failed(), 1);
  EXPECT_EQ(back.width, 2);
  EXPECT_TRUE(BitEqual(back.coefficients, t.coefficients));  // NaN rows included
  EXPECT_TRUE(BitEqual(back.train_rel_rms, t.train_rel_rms));
  EXPECT_TRUE(BitEqual(back.min_value, t.min_value));
  EXPECT_TRUE(BitEqual(back.albedo_max, t.albedo_max));
  EXPECT_TRUE(BitEqual(back.far_fraction, t.far_fraction));  // NaN: checks not run
  EXPECT_EQ(back.n_samples, t.n_samples);
  EXPECT_EQ(back.model.index, t.model.index);
  EXPECT_EQ(back.model.strings.at("command_line"), "test");
  EXPECT_EQ(dir.Entries(), 1);
}

TEST(TexelModels, OneTexelIsAnOrdinaryModel) {
  const TexelModels t = Sample(3);
  const Model m = t.Texel(2);
  ASSERT_EQ(m.coefficients.rows(), t.model.n_coefficients());
  ASSERT_EQ(m.coefficients.cols(), 2);
  // Coefficient k of channel c is at column k C + c.
  for (int k = 0; k < m.n_coefficients(); ++k)
    for (int c = 0; c < 2; ++c) EXPECT_EQ(m.coefficients(k, c), t.coefficients(2, 2 * k + c));
  EXPECT_EQ(m.numbers.at("n_samples"), 12);
  ExpectError([&] { t.Texel(1); }, {"texel 1", "not fitted"});
  ExpectError([&] { t.Texel(3); }, {"texel 3", "out of range"});
}

TEST(TexelModels, SlicesJoinInOrderOnly) {
  const TexelModels a = Sample(3, 0), b = Sample(2, 3);
  const TexelModels all = JoinTexelModels({a, b});
  EXPECT_EQ(all.n_texels(), 5);
  EXPECT_TRUE(BitEqual(all.coefficients.bottomRows(2), b.coefficients));
  EXPECT_EQ(all.errors[4], "too few samples");
  ExpectError([&] { JoinTexelModels({a, Sample(2, 4)}); }, {"do not join", "texel 4"});
  // A slice with no fitted texel carries no basis and joins with any.
  TexelModels none = Sample(1, 3);
  none.model = Model{};
  none.ok.setZero();
  none.coefficients.resize(1, 0);
  none.train_rms.resize(1, 0);
  none.train_rel_rms.resize(1, 0);
  none.min_value = none.albedo_max = none.far_fraction = Eigen::VectorXd::Constant(1, std::nan(""));
  const TexelModels joined = JoinTexelModels({a, none});
  EXPECT_EQ(joined.n_failed(), 2);
  EXPECT_TRUE(std::isnan(joined.coefficients(3, 0)));
  TexelModels other = Sample(2, 3);
  other.model.order = 3;
  other.model.index = hsh::MakeBasis(other.model.family, 3)->index();
  ExpectError([&] { JoinTexelModels({a, other}); }, {"texel 3", "basis"});
}

TEST(TexelModels, NothingFittedIsNotWritten) {
  ScratchDir dir;
  TexelModels t = Sample(2);
  t.model = Model{};
  ExpectError([&] { WriteTexelModels(dir / "t.h5", t); }, {dir / "t.h5", "no texel was fitted"});
  EXPECT_EQ(dir.Entries(), 0);
}

TEST(TexelModels, MalformedFilesAreReported) {
  ScratchDir dir;
  const TexelModels t = Sample(3);
  WriteTexelModels(dir / "good.h5", t);
  // Rewrites the good file's content with one dataset replaced.
  auto variant = [&](const std::string& name, const std::function<void(h5::File&)>& texels) {
    const std::string path = dir / name;
    h5::WriteAtomically(path, [&](h5::File& f) {
      h5::WriteFormat(f, "hsh-texel-models", 1);
      f.WriteString("/", "basis", "isotropic-hsh");
      f.WriteInteger("/", "order", 2);
      f.WriteStrings("/", "channels", t.model.channels);
      f.CreateGroup("/model");
      Eigen::MatrixXi index(t.model.n_coefficients(), 4);
      for (int k = 0; k < t.model.n_coefficients(); ++k)
        index.row(k) << t.model.index[k].n, t.model.index[k].m, t.model.index[k].p, t.model.index[k].q;
      f.WriteIntegers("/model/index", index);
      f.CreateGroup("/texels");
      texels(f);
    });
    return path;
  };
  auto rest = [&](h5::File& f, const Eigen::MatrixXd& coefficients, const Eigen::MatrixXi& ok) {
    f.WriteDoubles("/texels/coefficients", coefficients, 2);
    f.WriteIntegers("/texels/ok", ok, 1);
    f.WriteIntegers("/texels/n_samples", t.n_samples, 1);
    f.WriteDoubles("/texels/lambda", t.lambda, 1);
    f.WriteDoubles("/texels/train_rms", t.train_rms, 2);
    f.WriteDoubles("/texels/train_rel_rms", t.train_rel_rms, 2);
  };
  const std::string nan_fitted = variant("nan.h5", [&](h5::File& f) {
    Eigen::MatrixXi ok = Eigen::MatrixXi::Ones(3, 1);  // texel 1 claims to be fitted but is NaN
    rest(f, t.coefficients, ok);
  });
  ExpectError([&] { ReadTexelModels(nan_fitted); }, {nan_fitted, "/texels/coefficients", "row 1", "NaN"});
  const std::string short_ok = variant("short.h5", [&](h5::File& f) {
    rest(f, t.coefficients, Eigen::MatrixXi::Ones(2, 1));
  });
  ExpectError([&] { ReadTexelModels(short_ok); }, {short_ok, "/texels/ok", "T = 3"});
  const std::string narrow = variant("narrow.h5", [&](h5::File& f) {
    Eigen::MatrixXi ok = t.ok;
    rest(f, t.coefficients.leftCols(5), ok);
  });
  ExpectError([&] { ReadTexelModels(narrow); },
              {narrow, "/texels/coefficients", "[T, " + std::to_string(t.coefficients.cols()) + "]"});
  ExpectError([&] { ReadTexelModels(dir / "missing.h5"); }, {dir / "missing.h5"});
  // The same writer with the good datasets reads back (the variants above
  // differ from it only in the dataset each replaces).
  const std::string good = variant("good-variant.h5", [&](h5::File& f) {
    Eigen::MatrixXi ok = t.ok;
    rest(f, t.coefficients, ok);
  });
  const TexelModels good_back = ReadTexelModels(good);
  EXPECT_EQ(good_back.n_failed(), 1);
  // Written without the optional physical checks: NaN.
  EXPECT_TRUE(good_back.min_value.array().isNaN().all());
}

}  // namespace
}  // namespace hshfit
