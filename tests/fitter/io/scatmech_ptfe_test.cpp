// SCATMECH Zernike coefficients (libhsh scatmech.h) against the NIST PTFE
// measurements they were fitted to (imported through the PTFE importer).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "hsh/scatmech.h"
#include "hshfit/importers.h"

namespace hshfit {
namespace {

const std::string kDir = std::string(HSH_SHARED_DATA) + "/ptfe-nist";

// Germer's 532 nm fit reproduces the 532 nm data with rel_rms 0.93 %
// (NOTES.md, computed independently); the test allows up to 1 %.
constexpr double kMaxRelRms = 0.010;
// ... and a max relative error of 5.9 % (NOTES.md); allow 6 %.
constexpr double kMaxRel = 0.060;

struct Errors {
  double rel_rms, max_rel;
};

Errors Compare(const hsh::ZernikeExpansion& e, const Measurements& m, int channel) {
  const Eigen::VectorXd f = e.Evaluate(m.x);
  double sum = 0, max_rel = 0;
  int n = 0;
  for (Eigen::Index s = 0; s < m.size(); ++s) {
    const double v = m.value(s, channel);
    if (v <= 0) continue;
    const double r = (f[s] - v) / v;
    sum += r * r;
    max_rel = std::max(max_rel, std::fabs(r));
    ++n;
  }
  return {std::sqrt(sum / n), max_rel};
}

TEST(ScatmechPtfe, Germer532FitReproducesThe532nmData) {
  if (!std::filesystem::exists(kDir + "/PTFE.data.csv"))
    GTEST_SKIP() << "shared data absent: " << kDir << " (tests of the NIST PTFE data skipped)";
  const Measurements m = ImportPtfe(kDir + "/PTFE.data.csv");
  const auto e = hsh::ReadScatmechZernike(kDir + "/PTFE.532.coeff.csv", 0.532);
  EXPECT_EQ(e.order, 7);
  EXPECT_EQ((e.coefficients.array() != 0).count(), 40);  // the 40 unpolarised terms
  const Errors err = Compare(e, m, m.ChannelIndex("532nm"));
  std::printf("PTFE 532 nm: rel_rms %.4f %%, max %.3f %%\n", 100 * err.rel_rms, 100 * err.max_rel);
  EXPECT_LE(err.rel_rms, kMaxRelRms);
  EXPECT_LE(err.max_rel, kMaxRel);
}

}  // namespace
}  // namespace hshfit
