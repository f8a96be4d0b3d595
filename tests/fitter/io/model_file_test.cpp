// The HDF5 model file, Model helpers and SHA-256.
#include "hshfit/model_file.h"

#include <gtest/gtest.h>

#include <functional>
#include <tuple>

#include "internal/hdf5_util.h"
#include "hshfit/measurement_file.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

using testing::ExpectError;
using testing::ScratchDir;

Model SmallModel() {
  Model m;
  m.family = hsh::Family::kIsotropicHsh;
  m.order = 3;
  m.target = Target::kBrdfCosCos;
  const auto basis = hsh::MakeBasis(m.family, m.order);
  m.index = basis->index();
  m.index.erase(m.index.begin() + 5);  // a subset is allowed
  const int k = m.n_coefficients();
  m.coefficients = Eigen::MatrixXd::Random(k, 2);
  m.coefficients(0, 1) = -0.0;
  m.channels = {"R", "532nm"};
  m.lambda = 1e-3 / 3;
  m.solver = "qr";
  m.covariance = Eigen::MatrixXd::Random(k, k);
  m.sigma2 = Eigen::Vector2d(0.1, 1.0 / 7);
  m.noise = (Eigen::MatrixXd(2, 2) << 1e-4, 0.0, 1.0 / 3, 2.5e-3).finished();
  m.se_inflation = Eigen::Vector2d(1.0, 7.0 / 3);
  m.numbers = {{"train_rms", 0.1 / 3}, {"rank", 19}, {"nan_stat", std::nan("")}};
  m.strings = {{"command_line", "hshfit fit x.h5 --order 3"}, {"input_sha256", "abc"}};
  return m;
}

TEST(ModelFile, RoundTripIsBitIdentical) {
  ScratchDir dir;
  const Model m = SmallModel();
  WriteModel(dir / "m.h5", m);
  const Model r = ReadModel(dir / "m.h5");
  EXPECT_EQ(r.family, m.family);
  EXPECT_EQ(r.order, m.order);
  EXPECT_EQ(r.target, m.target);
  ASSERT_EQ(r.index.size(), m.index.size());
  for (size_t k = 0; k < m.index.size(); ++k) EXPECT_TRUE(r.index[k] == m.index[k]) << k;
  EXPECT_TRUE(testing::BitEqual(r.coefficients, m.coefficients));
  EXPECT_TRUE(testing::BitEqual(r.covariance, m.covariance));
  EXPECT_TRUE(testing::BitEqual(r.sigma2, m.sigma2));
  EXPECT_TRUE(testing::BitEqual(r.noise, m.noise));
  EXPECT_TRUE(testing::BitEqual(r.se_inflation, m.se_inflation));
  EXPECT_EQ(r.channels, m.channels);
  EXPECT_EQ(std::memcmp(&r.lambda, &m.lambda, sizeof(double)), 0);
  EXPECT_EQ(r.solver, m.solver);
  ASSERT_EQ(r.numbers.size(), m.numbers.size());
  for (const auto& [k, v] : m.numbers)
    EXPECT_EQ(std::memcmp(&r.numbers.at(k), &v, sizeof(double)), 0) << k;
  EXPECT_EQ(r.strings, m.strings);
  EXPECT_EQ(ReadFormatAttribute(dir / "m.h5"), "hsh-model");
}

TEST(ModelFile, WithoutOptionalDatasets) {
  ScratchDir dir;
  Model m = SmallModel();
  m.covariance.resize(0, 0);
  m.sigma2.resize(0);
  m.noise.resize(0, 0);  // files written before prediction intervals
  m.se_inflation.resize(0);  // files written before held-out model error
  m.numbers.clear();
  WriteModel(dir / "m.h5", m);
  const Model r = ReadModel(dir / "m.h5");
  EXPECT_EQ(r.covariance.size(), 0);
  EXPECT_EQ(r.sigma2.size(), 0);
  EXPECT_EQ(r.noise.size(), 0);
  EXPECT_EQ(r.se_inflation.size(), 0);
  EXPECT_TRUE(r.numbers.empty());
}

TEST(ModelFile, InvalidModelsAreNotWritten) {
  ScratchDir dir;
  const std::string path = dir / "m.h5";
  testing::WriteBytes(path, "old");
  Model m = SmallModel();
  m.index[0] = {9, 0, 9, 0};  // order 9 > 3
  ExpectError([&] { WriteModel(path, m); }, {path, "(9, 0, 9, 0)", "not a function of"});
  m = SmallModel();
  m.numbers["order"] = 1;
  ExpectError([&] { WriteModel(path, m); }, {"'order' is reserved"});
  m = SmallModel();
  m.channels = {"R"};
  ExpectError([&] { WriteModel(path, m); }, {"1 channel names for 2"});
  m = SmallModel();
  m.noise = Eigen::MatrixXd::Ones(1, 2);  // one row for two channels
  ExpectError([&] { WriteModel(path, m); }, {path, "noise model must be C x 2"});
  m = SmallModel();
  m.se_inflation = Eigen::VectorXd::Ones(3);  // three factors for two channels
  ExpectError([&] { WriteModel(path, m); }, {path, "se_inflation must have one entry per channel"});
  EXPECT_EQ(testing::ReadBytes(path), "old");
  EXPECT_EQ(dir.Entries(), 1);
}

// A model file with one index row and the given coefficients, written
// through the raw helpers (WriteModel would refuse the bad ones).
void WriteRawModel(const std::string& path, const std::string& basis, int order,
                   const Eigen::Vector4i& index, const Eigen::MatrixXd& coefficients,
                   const Eigen::MatrixXd& noise = {}) {
  h5::WriteAtomically(path, [&](h5::File& f) {
    h5::WriteFormat(f, "hsh-model", 1);
    f.WriteString("/", "basis", basis);
    f.WriteInteger("/", "order", order);
    f.WriteStrings("/", "channels", {"v"});
    f.CreateGroup("/model");
    f.WriteIntegers("/model/index", index.transpose());
    f.WriteDoubles("/model/coefficients", coefficients, 2);
    if (noise.size()) f.WriteDoubles("/model/noise", noise, 2);
  });
}

TEST(ModelFile, MalformedFilesAreReported) {
  ScratchDir dir;
  const Model m = SmallModel();
  WriteMeasurements(dir / "meas.h5", testing::SmallMeasurements(3, 1, 0, 2));
  EXPECT_NO_FATAL_FAILURE(ExpectError([&] { ReadModel(dir / "meas.h5"); },
                                      {"attribute format", "'hsh-measurements', expected 'hsh-model'"}));
  // A file whose index names a function outside the basis (n - l odd).
  WriteRawModel(dir / "bad_index.h5", "zernike-iso", 2, {1, 0, 1, 0}, Eigen::MatrixXd::Ones(1, 1));
  ExpectError([&] { ReadModel(dir / "bad_index.h5"); }, {"/model/index", "(1, 0, 1, 0)"});
  h5::WriteAtomically(dir / "bad_basis.h5", [&](h5::File& f) {
    h5::WriteFormat(f, "hsh-model", 1);
    f.WriteString("/", "basis", "spherical");
  });
  ExpectError([&] { ReadModel(dir / "bad_basis.h5"); }, {"attribute basis", "unknown basis family"});
  WriteRawModel(dir / "rows.h5", "isotropic-hsh", 1, {0, 0, 0, 0}, Eigen::MatrixXd::Ones(2, 1));
  ExpectError([&] { ReadModel(dir / "rows.h5"); }, {"/model/coefficients", "2 rows", "K = 1"});
  for (const auto& [name, noise, what] :
       {std::tuple{"noise_shape.h5", Eigen::MatrixXd::Ones(1, 3).eval(), "expected [C, 2]"},
        std::tuple{"noise_negative.h5", (Eigen::MatrixXd(1, 2) << 1.0, -1.0).finished(), "finite and >= 0"}}) {
    WriteRawModel(dir / name, "isotropic-hsh", 1, {0, 0, 0, 0}, Eigen::MatrixXd::Ones(1, 1), noise);
    ExpectError([&] { ReadModel(dir / name); }, {name, "/model/noise", what});
  }
  for (const auto& [name, phi, what] :
       {std::tuple{"phi_length.h5", Eigen::VectorXd::Ones(2).eval(), "length 2, expected C = 1"},
        std::tuple{"phi_below_1.h5", Eigen::VectorXd::Constant(1, 0.5).eval(), "finite and >= 1"}}) {
    WriteRawModel(dir / name, "isotropic-hsh", 1, {0, 0, 0, 0}, Eigen::MatrixXd::Ones(1, 1));
    h5::WriteAtomically(dir / name, [&](h5::File& f) {
      h5::WriteFormat(f, "hsh-model", 1);
      f.WriteString("/", "basis", "isotropic-hsh");
      f.WriteInteger("/", "order", 1);
      f.WriteStrings("/", "channels", {"v"});
      f.CreateGroup("/model");
      f.WriteIntegers("/model/index", Eigen::Vector4i(0, 0, 0, 0).transpose());
      f.WriteDoubles("/model/coefficients", Eigen::MatrixXd::Ones(1, 1), 2);
      f.WriteDoubles("/model/se_inflation", phi, 1);
    });
    ExpectError([&] { ReadModel(dir / name); }, {name, "/model/se_inflation", what});
  }
  const std::string bytes = testing::ReadBytes(dir / "meas.h5");
  testing::WriteBytes(dir / "trunc.h5", bytes.substr(0, bytes.size() / 2));
  ExpectError([&] { ReadModel(dir / "trunc.h5"); }, {"trunc.h5"});
}

TEST(Model, TargetNamesAndMakeBasis) {
  for (Target t : {Target::kBrdf, Target::kBrdfCosCos, Target::kBrdfCosCosSoft})
    EXPECT_EQ(TargetFromString(ToString(t)), t);
  ExpectError([] { TargetFromString("radiance"); }, {"unknown target 'radiance'"});
  Model m = SmallModel();
  EXPECT_EQ(m.MakeBasis()->size(), hsh::BasisSize(m.family, m.order));
  m.index.push_back(m.index[0]);
  ExpectError([&] { m.MakeBasis(); }, {"appears twice"});
}

// The optional attributes theta_h_warp and link (CONVENTIONS 3 and 6): read
// back as written, and absent from a file whose model is unwarped with the
// identity link (so such files are what they were before the attributes).
TEST(ModelFile, WarpAndLinkRoundTrip) {
  ScratchDir dir;
  Model m = SmallModel();
  WriteModel(dir / "plain.h5", m);
  {
    const h5::File f = h5::File::OpenRead(dir / "plain.h5");
    EXPECT_FALSE(f.HasAttribute("/", "theta_h_warp"));
    EXPECT_FALSE(f.HasAttribute("/", "link"));
  }
  const Model plain = ReadModel(dir / "plain.h5");
  EXPECT_EQ(plain.theta_h_warp, 1.0);
  EXPECT_EQ(plain.link, Link::kIdentity);

  m.family = hsh::Family::kHalfDiffHsh;
  m.theta_h_warp = 0.35;
  m.link = Link::kLog;
  m.index = hsh::MakeBasis(m.family, m.order)->index();
  m.coefficients = Eigen::MatrixXd::Random(m.n_coefficients(), 2);
  m.covariance.resize(0, 0);
  WriteModel(dir / "warped.h5", m);
  const Model r = ReadModel(dir / "warped.h5");
  EXPECT_EQ(r.theta_h_warp, 0.35);
  EXPECT_EQ(r.link, Link::kLog);
  EXPECT_EQ(r.MakeBasis()->theta_h_warp(), 0.35);
  EXPECT_EQ(r.numbers.count("theta_h_warp"), 0u) << "a reserved attribute, not a statistic";
  EXPECT_EQ(r.strings.count("link"), 0u) << "a reserved attribute, not a free string";
}

// The optional attributes theta_d_order and phi_d_order (degree caps,
// basis.h): absent from an uncapped model's file, read back as written, and
// the basis of the read model is the capped one.
TEST(ModelFile, DegreeCapsRoundTrip) {
  ScratchDir dir;
  Model m = SmallModel();
  m.family = hsh::Family::kHalfDiffHsh;
  m.order = 10;
  m.theta_h_warp = 0.5;
  m.index = hsh::MakeBasis(m.family, m.order, hsh::Part::kReciprocal, 0.5)->index();
  m.coefficients = Eigen::MatrixXd::Random(m.n_coefficients(), 2);
  m.covariance.resize(0, 0);
  WriteModel(dir / "plain.h5", m);
  {
    const h5::File f = h5::File::OpenRead(dir / "plain.h5");
    EXPECT_FALSE(f.HasAttribute("/", "theta_d_order"));
    EXPECT_FALSE(f.HasAttribute("/", "phi_d_order"));
  }
  EXPECT_FALSE(ReadModel(dir / "plain.h5").caps.any());

  m.caps = {4, 2};
  m.index = hsh::MakeBasis(m.family, m.order, hsh::Part::kReciprocal, 0.5, m.caps)->index();
  m.coefficients = Eigen::MatrixXd::Random(m.n_coefficients(), 2);
  WriteModel(dir / "capped.h5", m);
  const Model r = ReadModel(dir / "capped.h5");
  EXPECT_EQ(r.caps, (hsh::DegreeCaps{4, 2}));
  EXPECT_EQ(r.index, m.index);
  EXPECT_EQ(r.coefficients, m.coefficients);
  const auto basis = r.MakeBasis();
  EXPECT_EQ(basis->degree_caps(), r.caps);
  EXPECT_EQ(basis->size(), 11 * 8) << "(N + 1) x #{(p, q): p <= 4, q even <= min(p, 2)}";
  EXPECT_EQ(r.numbers.count("theta_d_order"), 0u) << "a reserved attribute, not a statistic";
  EXPECT_EQ(r.numbers.count("phi_d_order"), 0u);

  // A capped model whose index has a function the caps exclude is refused.
  m.index = hsh::MakeBasis(m.family, m.order, hsh::Part::kReciprocal, 0.5)->index();
  m.coefficients = Eigen::MatrixXd::Random(m.n_coefficients(), 2);
  ExpectError([&] { m.MakeBasis(); }, {"is not a function of", "theta_d order 4"});
}

// A model file of the constant function alone, `basis` at `order`, with the
// root attributes `attributes` writes (those under test).
std::string WriteConstantModel(const std::string& path, const std::string& basis, int order,
                               const std::function<void(h5::File&)>& attributes) {
  h5::WriteAtomically(path, [&](h5::File& f) {
    h5::WriteFormat(f, "hsh-model", 1);
    f.WriteString("/", "basis", basis);
    f.WriteInteger("/", "order", order);
    f.WriteStrings("/", "channels", {"v"});
    attributes(f);
    f.CreateGroup("/model");
    f.WriteIntegers("/model/index", Eigen::Vector4i(0, 0, 0, 0).transpose());
    f.WriteDoubles("/model/coefficients", Eigen::MatrixXd::Ones(1, 1), 2);
  });
  return path;
}

TEST(ModelFile, BadDegreeCapsAreReported) {
  ScratchDir dir;
  auto write = [&](const std::string& name, const std::string& basis, int theta_d, int phi_d) {
    return WriteConstantModel(dir / name, basis, 3, [&](h5::File& f) {
      f.WriteInteger("/", "theta_d_order", theta_d);
      if (phi_d != -1) f.WriteInteger("/", "phi_d_order", phi_d);
    });
  };
  const std::string negative = write("negative.h5", "halfdiff-hsh", -1, -1);
  ExpectError([&] { ReadModel(negative); }, {negative, "attribute theta_d_order", "out of range"});
  const std::string big = write("big.h5", "halfdiff-hsh", 2, 7);
  ExpectError([&] { ReadModel(big); }, {big, "attribute phi_d_order", "out of range [0, order 3]"});
  const std::string iso = write("iso.h5", "isotropic-hsh", 2, -1);
  ExpectError([&] { ReadModel(iso); }, {iso, "theta_d_order", "half/difference basis"});
  EXPECT_EQ(ReadModel(write("ok.h5", "halfdiff-hsh-aniso", 2, 0)).caps, (hsh::DegreeCaps{2, 0}));
  EXPECT_FALSE(ReadModel(write("noop.h5", "halfdiff-hsh", 3, -1)).caps.any()) << "P = N removes nothing";
}

// Target brdf-coscos-soft: the file states its eps (attribute coscos_eps,
// for readers outside hshfit), reads back, and a file with another eps or
// none is refused by name: it would be another fitted quantity.
TEST(ModelFile, SoftCosineTargetStatesItsEps) {
  ScratchDir dir;
  Model m = SmallModel();
  m.target = Target::kBrdfCosCosSoft;
  WriteModel(dir / "soft.h5", m);
  {
    const h5::File f = h5::File::OpenRead(dir / "soft.h5");
    ASSERT_TRUE(f.HasAttribute("/", "coscos_eps"));
    EXPECT_EQ(f.ReadDouble("/", "coscos_eps"), kSoftCosEps);
  }
  const Model r = ReadModel(dir / "soft.h5");
  EXPECT_EQ(r.target, Target::kBrdfCosCosSoft);
  EXPECT_EQ(r.numbers.count("coscos_eps"), 0u) << "a reserved attribute, not a statistic";
  m.target = Target::kBrdfCosCos;
  WriteModel(dir / "coscos.h5", m);
  EXPECT_FALSE(h5::File::OpenRead(dir / "coscos.h5").HasAttribute("/", "coscos_eps"));

  const std::string other = WriteConstantModel(dir / "other.h5", "isotropic-hsh", 1, [](h5::File& f) {
    f.WriteString("/", "target", "brdf-coscos-soft");
    f.WriteDouble("/", "coscos_eps", 0.05);
  });
  ExpectError([&] { ReadModel(other); }, {other, "attribute coscos_eps", "is not"});
  const std::string none = WriteConstantModel(dir / "none.h5", "isotropic-hsh", 1, [](h5::File& f) {
    f.WriteString("/", "target", "brdf-coscos-soft");
  });
  ExpectError([&] { ReadModel(none); }, {none, "attribute coscos_eps", "missing"});
}

// se_inflation_dof (the degrees of freedom of the model-error factor,
// noise_model.h) round-trips as a statistic; a value below 1 or not finite
// would make the interval's t quantile meaningless and is refused by name.
TEST(ModelFile, ModelErrorDofIsCheckedOnRead) {
  ScratchDir dir;
  Model m = SmallModel();
  m.numbers["se_inflation_dof"] = 4;
  WriteModel(dir / "ok.h5", m);
  EXPECT_EQ(ReadModel(dir / "ok.h5").numbers.at("se_inflation_dof"), 4.0);
  for (double bad : {0.5, -1.0, std::numeric_limits<double>::infinity()}) {
    const std::string path = WriteConstantModel(dir / "bad.h5", "isotropic-hsh", 1, [&](h5::File& f) {
      f.WriteDouble("/", "se_inflation_dof", bad);
    });
    ExpectError([&] { ReadModel(path); }, {path, "attribute se_inflation_dof", "must be finite and >= 1"});
  }
}

TEST(ModelFile, BadWarpOrLinkIsReported) {
  ScratchDir dir;
  auto write = [&](const std::string& name, const std::string& basis, double warp, const std::string& link) {
    return WriteConstantModel(dir / name, basis, 1, [&](h5::File& f) {
      f.WriteDouble("/", "theta_h_warp", warp);
      if (!link.empty()) f.WriteString("/", "link", link);
    });
  };
  const std::string zero = write("zero.h5", "halfdiff-hsh", 0.0, "");
  ExpectError([&] { ReadModel(zero); }, {zero, "attribute theta_h_warp", "out of range (0, 1]"});
  const std::string big = write("big.h5", "halfdiff-hsh-aniso", 1.5, "");
  ExpectError([&] { ReadModel(big); }, {big, "attribute theta_h_warp", "out of range"});
  const std::string iso = write("iso.h5", "isotropic-hsh", 0.5, "");
  ExpectError([&] { ReadModel(iso); }, {iso, "attribute theta_h_warp", "half/difference basis"});
  const std::string link = write("link.h5", "halfdiff-hsh", 0.5, "logit");
  ExpectError([&] { ReadModel(link); }, {link, "attribute link", "unknown link 'logit'"});
  EXPECT_EQ(ReadModel(write("ok.h5", "isotropic-hsh", 1.0, "identity")).theta_h_warp, 1.0);
}

TEST(Model, LinkNamesAndWarpChecks) {
  for (Link l : {Link::kIdentity, Link::kLog}) EXPECT_EQ(LinkFromString(ToString(l)), l);
  ExpectError([] { LinkFromString("exp"); }, {"unknown link 'exp'", "identity, log"});
  EXPECT_EQ(ThetaHWarpProblem(hsh::Family::kHalfDiffHsh, 0.5), "");
  EXPECT_EQ(ThetaHWarpProblem(hsh::Family::kZernikeIso, 1.0), "");
  EXPECT_NE(ThetaHWarpProblem(hsh::Family::kZernikeIso, 0.5), "");
  EXPECT_NE(ThetaHWarpProblem(hsh::Family::kHalfDiffHsh, std::nan("")), "");
  Model m = SmallModel();
  m.theta_h_warp = 0.5;  // isotropic-hsh has no half angle
  ExpectError([&] { m.MakeBasis(); }, {"theta_h warp", "isotropic-hsh"});
}

TEST(Sha256, KnownVectors) {
  ScratchDir dir;
  testing::WriteBytes(dir / "abc", "abc");
  EXPECT_EQ(Sha256File(dir / "abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  testing::WriteBytes(dir / "empty", "");
  EXPECT_EQ(Sha256File(dir / "empty"), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  ExpectError([&] { Sha256File(dir / "none"); }, {"cannot open"});
}

}  // namespace
}  // namespace hshfit
