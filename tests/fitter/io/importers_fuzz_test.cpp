// Seeded random corruption of small valid inputs (CSV, ALTA, HDF5): every
// variant must either import as valid measurements or throw hsh::Error --
// never crash, hang or throw anything else. Run under ASan + UBSan too
// (-DHSH_SANITIZE=ON).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <random>

#include "hshfit/importers.h"
#include "hshfit/measurement_file.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

using testing::ScratchDir;

// Variants per input; 3 x this many imports take ~2 s in a release build.
constexpr int kVariants = 1200;

std::string Corrupt(const std::string& bytes, std::mt19937_64& rng) {
  std::string b = bytes;
  std::uniform_int_distribution<int> kind(0, 4), count(1, 4), byte(0, 255);
  static const std::string kTokens[] = {",", "\n", "-", "e", "nan", "inf", "1e308", "#", " ", "9", "."};
  const int n = count(rng);
  for (int k = 0; k < n && !b.empty(); ++k) {
    std::uniform_int_distribution<size_t> pos(0, b.size() - 1);
    switch (kind(rng)) {
      case 0:  // flip one bit
        b[pos(rng)] ^= static_cast<char>(1 << (byte(rng) % 8));
        break;
      case 1:  // random byte
        b[pos(rng)] = static_cast<char>(byte(rng));
        break;
      case 2:  // truncate
        b.resize(pos(rng));
        break;
      case 3:  // insert a token that text parsers care about
        b.insert(pos(rng), kTokens[byte(rng) % (sizeof kTokens / sizeof kTokens[0])]);
        break;
      default:  // delete a byte
        b.erase(pos(rng), 1);
        break;
    }
  }
  return b;
}

struct Outcome {
  int imported = 0, rejected = 0;
};

Outcome Fuzz(const std::string& valid, const std::string& path, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Outcome o;
  for (int v = 0; v < kVariants; ++v) {
    testing::WriteBytes(path, Corrupt(valid, rng));
    try {
      const Measurements m = Import(path);
      m.Validate(path);  // what is returned is valid
      EXPECT_GT(m.size(), 0);
      ++o.imported;
    } catch (const hsh::Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << "variant " << v << ": " << e.what();
      ++o.rejected;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "variant " << v << ": not an hsh::Error: " << e.what();
    }
  }
  return o;
}

TEST(ImportersFuzz, CorruptedInputsImportOrFailCleanly) {
  ScratchDir dir;
  const auto start = std::chrono::steady_clock::now();
  const Measurements m = testing::SmallMeasurements(6, 2, 1, 5);
  ExportCsv(dir / "valid.csv", m);
  WriteMeasurements(dir / "valid.h5", m);
  const std::string alta =
      "#DIM 3 1\n#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n#PARAM_OUT INV_STERADIAN_COSINE_FACTOR\n"
      "0.26 -0.5 0.1 0.5\n0.26 0.3 -0.2 1.5\n0.52 0.0 0.7 2.5\n1.04 1.2 0.3 0.25\n";
  const struct {
    const char* name;
    std::string bytes;
  } inputs[] = {{"csv", testing::ReadBytes(dir / "valid.csv")},
                {"alta", alta},
                {"hdf5", testing::ReadBytes(dir / "valid.h5")}};
  // HSH_FUZZ_SEED=<n> explores other variants (the default is fixed).
  const char* env = std::getenv("HSH_FUZZ_SEED");
  const std::uint64_t seed = env ? std::strtoull(env, nullptr, 10) : 1000;
  int total = 0;
  for (size_t k = 0; k < 3; ++k) {
    ASSERT_NO_THROW(testing::WriteBytes(dir / "x", inputs[k].bytes); Import(dir / "x"));
    const Outcome o = Fuzz(inputs[k].bytes, dir / (std::string("fuzz.") + inputs[k].name), seed + k);
    std::printf("%s: %d variants imported, %d rejected with hsh::Error\n", inputs[k].name,
                o.imported, o.rejected);
    EXPECT_EQ(o.imported + o.rejected, kVariants);
    EXPECT_GT(o.rejected, 0);  // the corruption does reach the parsers
    total += o.imported + o.rejected;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%d corrupted variants in %.2f s\n", total, seconds);
}

}  // namespace
}  // namespace hshfit
