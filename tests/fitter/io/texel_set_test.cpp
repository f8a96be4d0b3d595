// The spatially varying measurement set: layout, file round trip, errors,
// and the split of texels over processes.
#include "hshfit/texel_set.h"

#include <gtest/gtest.h>

#include "internal/hdf5_util.h"
#include "hshfit/measurement_file.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

using testing::BitEqual;
using testing::ExpectError;
using testing::ScratchDir;
using testing::SmallMeasurements;

// Three texels of 5, 0 (unobserved) and 7 samples.
Measurements ThreeTexels(TexelLayout* layout) {
  return JoinTexels({SmallMeasurements(5, 2, 1, 1), SmallMeasurements(0, 2, 1, 2), SmallMeasurements(7, 2, 1, 3)},
                    layout);
}

TEST(TexelSet, RoundTripKeepsSamplesAndLayout) {
  ScratchDir dir;
  TexelLayout layout;
  const Measurements m = ThreeTexels(&layout);
  EXPECT_EQ(layout.offsets, (std::vector<Eigen::Index>{0, 5, 5, 12}));
  layout.width = 3;
  WriteTexelSet(dir / "set.h5", m, layout);
  EXPECT_TRUE(HasTexelLayout(dir / "set.h5"));
  const TexelLayout back = ReadTexelLayout(dir / "set.h5");
  EXPECT_EQ(back.offsets, layout.offsets);
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.n_texels(), 3);
  // The set is still an ordinary measurement file.
  const Measurements all = ReadMeasurements(dir / "set.h5");
  EXPECT_TRUE(BitEqual(all.value, m.value));
  EXPECT_TRUE(BitEqual(all.sigma, m.sigma));
  EXPECT_TRUE(BitEqual(all.x.theta_o, m.x.theta_o));
  // Texel 2's rows are those of its own set.
  const Measurements t2 = ReadMeasurements(dir / "set.h5", back.begin(2), back.end(2));
  EXPECT_TRUE(BitEqual(t2.value, SmallMeasurements(7, 2, 1, 3).value));
  EXPECT_EQ(dir.Entries(), 1);  // no temporary file left
}

TEST(TexelSet, PlainMeasurementFileHasNoLayout) {
  ScratchDir dir;
  WriteMeasurements(dir / "plain.h5", SmallMeasurements(4, 1, 0, 1));
  EXPECT_FALSE(HasTexelLayout(dir / "plain.h5"));
  ExpectError([&] { ReadTexelLayout(dir / "plain.h5"); }, {dir / "plain.h5", "/texels", "not a spatially varying"});
}

TEST(TexelSet, InvalidLayoutsAreReportedAndNotWritten) {
  ScratchDir dir;
  TexelLayout layout;
  const Measurements m = ThreeTexels(&layout);
  const struct {
    std::vector<Eigen::Index> offsets;
    std::string says;
  } bad[] = {{{0}, "at least one texel"},
             {{1, 5, 12}, "entry 0 is 1"},
             {{0, 6, 5, 12}, "entry 2 (5) is below entry 1 (6)"},
             {{0, 5, 11}, "last entry is 11, expected the sample count S = 12"}};
  for (const auto& b : bad) {
    TexelLayout l;
    l.offsets = b.offsets;
    ExpectError([&] { WriteTexelSet(dir / "bad.h5", m, l); }, {dir / "bad.h5", "/texels/offsets", b.says}, b.says);
  }
  EXPECT_EQ(dir.Entries(), 0);
}

TEST(TexelSet, MalformedOffsetsInAFileAreReported) {
  ScratchDir dir;
  TexelLayout layout;
  const Measurements m = ThreeTexels(&layout);
  // The samples of `m` with /texels/offsets written as given.
  auto with_offsets = [&](const std::string& name, const Eigen::MatrixXi& offsets, int rank) {
    const std::string path = dir / name;
    h5::WriteAtomically(path, [&](h5::File& g) {
      h5::WriteFormat(g, "hsh-measurements", 1);
      g.WriteString("/", "quantity", "brdf");
      g.CreateGroup("/samples");
      g.WriteDoubles("/samples/theta_i", m.x.theta_i, 1);
      g.WriteDoubles("/samples/phi_i", m.x.phi_i, 1);
      g.WriteDoubles("/samples/theta_o", m.x.theta_o, 1);
      g.WriteDoubles("/samples/phi_o", m.x.phi_o, 1);
      g.WriteDoubles("/samples/value", m.value, 2);
      g.WriteStrings("/samples/value", "channels", m.channels);
      g.CreateGroup("/texels");
      g.WriteIntegers("/texels/offsets", offsets, rank);
    });
    return path;
  };
  Eigen::MatrixXi short_offsets(3, 1);
  short_offsets << 0, 5, 9;
  const std::string a = with_offsets("short.h5", short_offsets, 1);
  ExpectError([&] { ReadTexelLayout(a); }, {a, "/texels/offsets", "expected the sample count S = 12"});
  Eigen::MatrixXi two_d(2, 2);
  two_d << 0, 5, 5, 12;
  const std::string b = with_offsets("twod.h5", two_d, 2);
  ExpectError([&] { ReadTexelLayout(b); }, {b, "/texels/offsets", "1-D"});
  // The same writer with valid offsets gives a readable set.
  Eigen::MatrixXi good(4, 1);
  good << 0, 5, 5, 12;
  EXPECT_EQ(ReadTexelLayout(with_offsets("good.h5", good, 1)).offsets, (std::vector<Eigen::Index>{0, 5, 5, 12}));
}

TEST(TexelSet, JoinRefusesTexelsThatDoNotShareChannels) {
  TexelLayout layout;
  ExpectError([&] { JoinTexels({SmallMeasurements(3, 2, 0, 1), SmallMeasurements(3, 1, 0, 2)}, &layout); },
              {"texel 1", "channels"});
  ExpectError([&] { JoinTexels({SmallMeasurements(3, 1, 1, 1), SmallMeasurements(3, 1, 0, 2)}, &layout); },
              {"texel 1", "sigma"});
  // Texels sharing them join, whatever their sizes.
  const Measurements joined = JoinTexels({SmallMeasurements(3, 2, 1, 1), SmallMeasurements(4, 2, 1, 2)}, &layout);
  EXPECT_EQ(joined.size(), 7);
  EXPECT_EQ(layout.offsets, (std::vector<Eigen::Index>{0, 3, 7}));
}

TEST(TexelSet, SplitBalancesSamplesOverContiguousRanges) {
  TexelLayout even;
  for (int t = 0; t <= 10; ++t) even.offsets.push_back(100 * t);
  EXPECT_EQ(SplitTexels(even, 1), (std::vector<Eigen::Index>{0, 10}));
  EXPECT_EQ(SplitTexels(even, 2), (std::vector<Eigen::Index>{0, 5, 10}));
  // One heavy texel: it forms a part of its own.
  TexelLayout heavy;
  heavy.offsets = {0, 1000, 1001, 1002, 1003, 1004};
  EXPECT_EQ(SplitTexels(heavy, 2), (std::vector<Eigen::Index>{0, 1, 5}));
  // More parts than texels: boundaries stay ordered and cover every texel once.
  TexelLayout few;
  few.offsets = {0, 3, 6};
  const auto b = SplitTexels(few, 5);
  ASSERT_EQ(b.size(), 6u);
  EXPECT_EQ(b.front(), 0);
  EXPECT_EQ(b.back(), 2);
  for (size_t r = 1; r < b.size(); ++r) EXPECT_LE(b[r - 1], b[r]);
  // Random sizes: each part holds at most S / parts plus one texel's samples.
  TexelLayout random;
  random.offsets = {0};
  std::mt19937 rng(7);
  for (int t = 0; t < 500; ++t) random.offsets.push_back(random.offsets.back() + static_cast<int>(rng() % 50));
  const Eigen::Index total = random.offsets.back();
  for (int parts : {2, 3, 7}) {
    const auto s = SplitTexels(random, parts);
    for (int r = 0; r < parts; ++r) {
      const Eigen::Index rows = random.offsets[static_cast<size_t>(s[r + 1])] - random.offsets[static_cast<size_t>(s[r])];
      EXPECT_LE(rows, total / parts + 50) << parts << " parts, part " << r;
    }
  }
}

}  // namespace
}  // namespace hshfit
