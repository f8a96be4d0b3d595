// MERL .binary read and write, on files generated from analytic functions
// (no real MERL data is needed).
#include "hshfit/merl.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hshfit/importers.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

using testing::ExpectError;
using testing::ScratchDir;

// A smooth positive reciprocal "BRDF" with a different shape per channel.
std::array<double, 3> Analytic(const hsh::Direction& in, const hsh::Direction& out) {
  const double ci = std::cos(in.theta), co = std::cos(out.theta);
  const double dphi = std::cos(out.phi - in.phi);
  return {0.3 + ci * co, 1.0 + 0.5 * dphi * std::sin(in.theta) * std::sin(out.theta),
          0.2 + (ci + co) * (ci + co)};
}

// Stored value = f / scale and read value = stored * scale: two roundings of
// 2^-53 each, plus the check's own division, measured against 1 where the
// doubles are 2.2e-16 apart: up to 4.4e-16 seen; allow 1e-15.
constexpr double kScaleRoundTripTol = 1e-15;

TEST(Merl, CellCentresFallIntoTheirOwnCells) {
  std::vector<int> cells;
  const hsh::DirectionPairs x = MerlCellCentres(&cells);
  ASSERT_EQ(static_cast<size_t>(x.size()), cells.size());
  EXPECT_GT(x.size(), kMerlCells / 2);  // about 2/3 of the cells lie above the horizon
  EXPECT_LT(x.size(), kMerlCells);
  for (Eigen::Index s = 0; s < x.size(); s += 97) {
    ASSERT_EQ(MerlCell(x.in(s), x.out(s)), cells[s]) << "sample " << s;
    // The swapped pair is the same cell (reciprocity folds phi_d into [0, pi)).
    ASSERT_EQ(MerlCell(x.out(s), x.in(s)), cells[s]) << "sample " << s;
  }
}

TEST(Merl, WriteFromFunctionThenReadReproducesItAtTheCellCentres) {
  ScratchDir dir;
  const std::string path = dir / "f.binary";
  WriteMerl(path, Analytic);
  EXPECT_EQ(std::filesystem::file_size(path), 12u + 3u * 8u * kMerlCells);
  EXPECT_EQ(DetectFormat(path), InputFormat::kMerl);
  const Measurements m = Import(path);
  EXPECT_EQ(m.channels, (std::vector<std::string>{"R", "G", "B"}));
  EXPECT_EQ(m.size(), MerlCellCentres().size());
  double worst = 0;
  for (Eigen::Index s = 0; s < m.size(); ++s) {
    const auto f = Analytic(m.x.in(s), m.x.out(s));
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(m.value(s, c) / f[c] - 1));
  }
  EXPECT_LE(worst, kScaleRoundTripTol);

  // Read -> write the measurements -> read: the same cells and values.
  WriteMerl(dir / "g.binary", m);
  const Measurements r = ReadMerl(dir / "g.binary");
  ASSERT_EQ(r.size(), m.size());
  EXPECT_TRUE(testing::BitEqual(r.x.theta_i, m.x.theta_i));
  EXPECT_LE(((r.value - m.value).cwiseAbs().array() / m.value.array()).maxCoeff(), kScaleRoundTripTol);
}

TEST(Merl, NegativeCellsAreInvalidAndSkipped) {
  ScratchDir dir;
  const hsh::DirectionPairs x = MerlCellCentres();
  Measurements m;
  m.x = x.Slice(0, 1000);
  m.value = Eigen::MatrixXd::Constant(1000, 3, 0.5);
  m.channels = {"R", "G", "B"};
  WriteMerl(dir / "part.binary", m);  // every other cell is -1
  const Measurements r = ReadMerl(dir / "part.binary");
  EXPECT_EQ(r.size(), 1000);
  EXPECT_TRUE(testing::BitEqual(r.x.phi_o, m.x.phi_o));
  m.value(3, 1) = -0.1;
  ExpectError([&] { WriteMerl(dir / "neg.binary", m); }, {"row 3", "channel G", ">= 0"});
  EXPECT_FALSE(std::filesystem::exists(dir / "neg.binary"));
  m.value(3, 1) = 0.1;
  m.x.set(1, m.x.in(0), m.x.out(0));
  ExpectError([&] { WriteMerl(dir / "dup.binary", m); }, {"samples 0 and 1", "same MERL cell"});
  m.channels = {"X", "Y", "Z"};
  ExpectError([&] { WriteMerl(dir / "xyz.binary", m); }, {"channels R, G, B"});
}

TEST(Merl, MalformedFilesAreReported) {
  ScratchDir dir;
  WriteMerl(dir / "f.binary", Analytic);
  const std::string bytes = testing::ReadBytes(dir / "f.binary");
  testing::WriteBytes(dir / "short.binary", bytes.substr(0, bytes.size() - 8));
  EXPECT_NO_FATAL_FAILURE(ExpectError([&] { ReadMerl(dir / "short.binary"); }, {"short.binary", "truncated MERL file"}));
  testing::WriteBytes(dir / "long.binary", bytes + "x");
  ExpectError([&] { ReadMerl(dir / "long.binary"); }, {"longer than"});
  std::string dims = bytes;
  dims[0] = 45;
  testing::WriteBytes(dir / "dims.binary", dims);
  ExpectError([&] { ReadMerl(dir / "dims.binary"); }, {"dimensions 45 x 90 x 180"});
  std::string nan = bytes;
  const double v = std::nan("");
  std::memcpy(nan.data() + 12 + 8 * 100, &v, 8);  // a cell above the horizon
  testing::WriteBytes(dir / "nan.binary", nan);
  ExpectError([&] { ReadMerl(dir / "nan.binary"); }, {"cell (0, 0, 100)", "not finite"});
  std::string none(bytes.size(), '\0');
  std::memcpy(none.data(), bytes.data(), 12);
  const double minus_one = -1;
  for (size_t k = 12; k < none.size(); k += 8) std::memcpy(none.data() + k, &minus_one, 8);
  testing::WriteBytes(dir / "none.binary", none);
  ExpectError([&] { ReadMerl(dir / "none.binary"); }, {"no valid MERL cell"});
}

}  // namespace
}  // namespace hshfit
