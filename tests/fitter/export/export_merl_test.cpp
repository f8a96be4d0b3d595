// The MERL export (export_merl.cpp): the file read back by an independent
// reader written here (MERL's reference BRDFRead.cpp index functions and
// coordinate conversion, not merl.cpp) holds PredictBrdf (what `hshfit eval`
// reports) at each cell's start angles, clamped at 0, with R = G = B for a
// one-channel model and the channels in order for three.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "export_test_util.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/model_export.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

using testing::ChosenModel;
using testing::ScratchDir;

constexpr double kPi = 3.14159265358979323846;
constexpr int kTh = 90, kTd = 90, kPd = 180, kCells = kTh * kTd * kPd;
constexpr double kScale[3] = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};

// --- An independent reader: MERL's BRDFRead.cpp, transcribed. ---
struct MerlFile {
  std::vector<double> data;  // 3 * kCells stored (scaled) values
};

MerlFile ReadMerlIndependently(const std::string& path) {
  const std::string bytes = testing::ReadBytes(path);
  MerlFile f;
  EXPECT_EQ(bytes.size(), 12 + 3 * sizeof(double) * kCells);
  if (bytes.size() != 12 + 3 * sizeof(double) * kCells) return f;
  std::int32_t dims[3];
  std::memcpy(dims, bytes.data(), 12);
  EXPECT_EQ(dims[0], 90);
  EXPECT_EQ(dims[1], 90);
  EXPECT_EQ(dims[2], 180);
  f.data.resize(3 * static_cast<size_t>(kCells));
  std::memcpy(f.data.data(), bytes.data() + 12, f.data.size() * sizeof(double));
  return f;
}

void Rotate(const double v[3], const double axis[3], double angle, double out[3]) {
  const double c = std::cos(angle), s = std::sin(angle);
  const double dot = axis[0] * v[0] + axis[1] * v[1] + axis[2] * v[2];
  const double cross[3] = {axis[1] * v[2] - axis[2] * v[1], axis[2] * v[0] - axis[0] * v[2],
                           axis[0] * v[1] - axis[1] * v[0]};
  for (int k = 0; k < 3; ++k) out[k] = v[k] * c + axis[k] * dot * (1 - c) + cross[k] * s;
}

void Normalize(double v[3]) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int k = 0; k < 3; ++k) v[k] /= n;
}

// std_coords_to_half_diff_coords + lookup_brdf_val's index.
int ReferenceIndex(double theta_in, double fi_in, double theta_out, double fi_out) {
  double in[3] = {std::sin(theta_in) * std::cos(fi_in), std::sin(theta_in) * std::sin(fi_in), std::cos(theta_in)};
  double out[3] = {std::sin(theta_out) * std::cos(fi_out), std::sin(theta_out) * std::sin(fi_out),
                   std::cos(theta_out)};
  Normalize(in);
  Normalize(out);
  double half[3] = {(in[0] + out[0]) / 2, (in[1] + out[1]) / 2, (in[2] + out[2]) / 2};
  Normalize(half);
  const double theta_half = std::acos(half[2]), fi_half = std::atan2(half[1], half[0]);
  const double bi_normal[3] = {0, 1, 0}, normal[3] = {0, 0, 1};
  double temp[3], diff[3];
  Rotate(in, normal, -fi_half, temp);
  Rotate(temp, bi_normal, -theta_half, diff);
  const double theta_diff = std::acos(diff[2]);
  double fi_diff = std::atan2(diff[1], diff[0]);
  int th = 0;
  if (theta_half > 0) th = static_cast<int>(std::sqrt(theta_half / (kPi / 2) * kTh * kTh));
  th = std::min(std::max(th, 0), kTh - 1);
  int td = std::min(std::max(static_cast<int>(theta_diff / (kPi * 0.5) * kTd), 0), kTd - 1);
  if (fi_diff < 0) fi_diff += kPi;
  int pd = std::min(std::max(static_cast<int>(fi_diff / kPi * 360 / 2), 0), kPd - 1);
  return pd + td * kPd + th * kPd * kTd;
}

// Cell (i, j, k) at fraction `at` of its extent -> (u_i, u_o) by rotating d
// into the frame of h (phi_h = 0): u_i = R_y(theta_h) d, u_o = 2 (u_i . h) h - u_i.
// Returns the polar angles and azimuths; z components in zi, zo.
void CellDirections(int cell, double at, hsh::Direction* in, hsh::Direction* out, double* zi, double* zo) {
  const int i = cell / (kTd * kPd), j = (cell / kPd) % kTd, k = cell % kPd;
  const double th = (kPi / 2) * ((i + at) / kTh) * ((i + at) / kTh);
  const double td = (j + at) * (kPi / 2) / kTd, pd = (k + at) * kPi / kPd;
  const double d[3] = {std::sin(td) * std::cos(pd), std::sin(td) * std::sin(pd), std::cos(td)};
  const double h[3] = {std::sin(th), 0, std::cos(th)};
  const double ui[3] = {std::cos(th) * d[0] + std::sin(th) * d[2], d[1], -std::sin(th) * d[0] + std::cos(th) * d[2]};
  const double dot = ui[0] * h[0] + ui[1] * h[1] + ui[2] * h[2];
  const double uo[3] = {2 * dot * h[0] - ui[0], 2 * dot * h[1] - ui[1], 2 * dot * h[2] - ui[2]};
  auto angles = [](const double v[3]) {
    double phi = std::atan2(v[1], v[0]);
    if (phi < 0) phi += 2 * kPi;
    return hsh::Direction{std::acos(std::min(1.0, std::max(-1.0, v[2]))), phi};
  };
  *in = angles(ui);
  *out = angles(uo);
  *zi = ui[2];
  *zo = uo[2];
}

// Direction pairs rounding differently along the two conversions (library
// and this test's) change f by ~1e-16 |grad f|; the stored value is f / scale
// * scale (2 roundings). 1e-12 of the largest |f| is far above both and far
// below any indexing or angle mistake (neighbouring cells differ by ~1e-2).
constexpr double kMerlTol = 1e-12;
// Directions within this of the horizon may be classified either way by the
// two conversions (the library accepts theta <= pi/2 + 1e-9).
constexpr double kHorizonBand = 1e-8;

// Half/difference families are discontinuous at theta_h = 0 (basis.h: phi_h
// is undefined there and phi_d jumps with it), and a direction pair at
// theta_h = 0 carries phi_h only as rounding noise: cells i = 0 hold
// whichever side that noise picks, so they are not compared for them.
bool DefinedAtNormalHalfVector(hsh::Family f) {
  return f != hsh::Family::kHalfDiffHsh && f != hsh::Family::kHalfDiffHshAniso;
}

// And near theta_h = 0 the same noise moves phi_h (so phi_d) by ~1e-16 /
// sin(theta_h) (halfdiff.h): at i = 1 (theta_h = 1.9e-4) ~5e-13 rad, times
// |df/dphi_d| <= ~q_max |f|. Allowed: 1e-13 / sin(theta_h) of the largest |f|
// (5e-10 at i = 1, 3e-12 at i = 10), still far below a one-cell shift.
double PhiHTolerance(hsh::Family f, int cell, double scale) {
  if (DefinedAtNormalHalfVector(f)) return 0.0;
  const double u = static_cast<double>(cell / (kTd * kPd)) / kTh;
  return 1e-13 * scale / std::sin(kPi / 2 * u * u);
}

void CheckMerl(const Model& model, int stride) {
  ScratchDir dir;
  const std::string path = dir / "model.binary";
  const ExportSummary s = ExportModel(model, ExportFormat::kMerl, path);
  EXPECT_EQ(s.format, "merl");
  EXPECT_EQ(s.n_values, 3LL * kCells);
  const MerlFile f = ReadMerlIndependently(path);
  ASSERT_EQ(f.data.size(), 3u * kCells);

  std::vector<int> above;
  hsh::DirectionPairs x;
  std::vector<hsh::Direction> ins, outs;
  long long clear_below = 0, band = 0;
  for (int cell = 0; cell < kCells; ++cell) {
    hsh::Direction a, b;
    double zi, zo;
    CellDirections(cell, 0.0, &a, &b, &zi, &zo);
    const double z = std::min(zi, zo);
    if (std::abs(z) < kHorizonBand) {
      ++band;
      continue;
    }
    if (z < 0) {
      ++clear_below;
      for (int c = 0; c < 3; ++c) EXPECT_EQ(f.data[static_cast<size_t>(c) * kCells + cell], 0.0) << "cell " << cell;
      continue;
    }
    if (cell % stride) continue;
    if (cell < kTd * kPd && !DefinedAtNormalHalfVector(model.family)) continue;
    above.push_back(cell);
    ins.push_back(a);
    outs.push_back(b);
  }
  EXPECT_GE(s.n_below_horizon, clear_below);
  EXPECT_LE(s.n_below_horizon, clear_below + band);
  x.resize(static_cast<Eigen::Index>(above.size()));
  for (size_t k = 0; k < above.size(); ++k) x.set(static_cast<Eigen::Index>(k), ins[k], outs[k]);
  const Eigen::MatrixXd expected = PredictBrdf(model, x);
  const double scale = expected.cwiseAbs().maxCoeff();
  const double tol = kMerlTol * scale;
  long long negative = 0;
  for (size_t k = 0; k < above.size(); ++k) {
    for (int c = 0; c < 3; ++c) {
      const double e = expected(static_cast<Eigen::Index>(k), model.n_channels() == 1 ? 0 : c);
      negative += e < 0;
      const double got = f.data[static_cast<size_t>(c) * kCells + above[k]] * kScale[c];
      ASSERT_NEAR(got, std::max(e, 0.0), tol + PhiHTolerance(model.family, above[k], scale))
          << "cell " << above[k] << " channel " << c;
    }
  }
  // Sampled cells with negative f are a subset of the clamped ones.
  EXPECT_LE(negative, s.n_clamped);
  if (negative > 0) {
    EXPECT_GT(s.n_clamped, 0);
  }

  // The reference reader's lookup of a point inside each sampled cell lands
  // on that cell: the layout is the one MERL's reader expects.
  int looked_up = 0;
  for (const int cell : above) {
    hsh::Direction a, b;
    double zi, zo;
    CellDirections(cell, 0.5, &a, &b, &zi, &zo);
    if (std::min(zi, zo) < kHorizonBand) continue;
    ++looked_up;
    ASSERT_EQ(ReferenceIndex(a.theta, a.phi, b.theta, b.phi), cell);
  }
  EXPECT_GT(looked_up, static_cast<int>(above.size()) / 2);
}

TEST(ExportMerl, OneChannelModelFillsRgbAtCellStartAngles) {
  // Order 4 with these coefficients goes negative in places (clamping checked).
  Model m = ChosenModel(hsh::Family::kIsotropicHsh, 4, 1, 21);
  m.coefficients(0, 0) = 0.3;
  ASSERT_NO_FATAL_FAILURE(CheckMerl(m, 29));
}

TEST(ExportMerl, ThreeChannelHalfDiffModelMapsChannelsInOrder) {
  ASSERT_NO_FATAL_FAILURE(CheckMerl(ChosenModel(hsh::Family::kHalfDiffHsh, 3, 3, 22), 31));
}

TEST(ExportMerl, ClampsNegativeValuesAndCountsThem) {
  // f = constant -1 everywhere (a single negative coefficient of H_0 x H_0).
  Model m = ChosenModel(hsh::Family::kIsotropicHsh, 0, 1, 1);
  m.coefficients(0, 0) = -1.0;
  long long clamped = -1, below = -1;
  const std::vector<double> t = MerlTable(m, &clamped, &below);
  EXPECT_EQ(clamped, 3 * (kCells - below));
  EXPECT_GT(below, 0);
  for (const double v : t) ASSERT_EQ(v, 0.0);
}

TEST(ExportMerl, RefusesTwoChannelsAndLeavesNoFile) {
  ScratchDir dir;
  const std::string path = dir / "out.binary";
  testing::WriteBytes(path, "keep me");
  testing::ExpectError([&] { ExportModel(ChosenModel(hsh::Family::kIsotropicHsh, 1, 2, 1), ExportFormat::kMerl, path); },
                       {"MERL export needs a model with 1 channel", "has 2"});
  EXPECT_EQ(testing::ReadBytes(path), "keep me");
  EXPECT_EQ(dir.Entries(), 1);
}

}  // namespace
}  // namespace hshfit
