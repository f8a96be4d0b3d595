// The theta_h warp of the half/difference families (basis.h, halfdiff_basis.cpp)
// beyond the invariant checks basis_test runs on the warped families too
// (orthonormality under sin(u) du d omega_d, bit-exact reciprocity, prefix,
// isotropy, fast vs reference, block evaluation): gamma = 1 is today's family
// bit for bit, and a warped function at a pair is the unwarped one at the pair
// whose theta_h is the warped angle.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "hsh/basis.h"
#include "hsh/halfdiff.h"
#include "test_util.h"

namespace hsh {
namespace {

using test::MaxDiff;
using test::Str;

constexpr Family kHalfDiffFamilies[] = {Family::kHalfDiffHsh, Family::kHalfDiffHshAniso};
constexpr Part kParts[] = {Part::kReciprocal, Part::kComplement};

// gamma = 1 takes no code path of its own: the values are the default
// basis's, bit for bit, at every order the fitter uses and beyond.
TEST(HalfDiffBasisWarp, GammaOneIsTheUnwarpedFamilyBitForBit) {
  const auto x = test::RandomPairs(300, 901);
  for (Family f : kHalfDiffFamilies)
    for (Part part : kParts)
      for (int order : {0, 3, 8}) {
        const auto plain = MakeBasis(f, order, part);
        const auto one = MakeBasis(f, order, part, 1.0);
        const MaxDiff d = test::MaxAbsDiff(one->Evaluate(x), plain->Evaluate(x));
        EXPECT_EQ(d.value, 0.0) << Str(*one) << " " << test::StrPair(x, d.row);
        EXPECT_EQ(one->index(), plain->index()) << Str(*one);
      }
}

// B_gamma(u_i, u_o) = B_1(u_i', u_o') where (u_i', u_o') has the same
// (phi_h, theta_d, phi_d) and theta_h' = WarpThetaH(theta_h): what the warp
// means, checked through the pairs rather than the angles (the primed pair
// may lie below the horizon, which Evaluate accepts). Pairs with theta_h
// near 0 are skipped: there phi_d is ill-conditioned (halfdiff.h) and the
// round trip through FromHalfDiff moves it by ~1e-16 / sin(theta_h).
TEST(HalfDiffBasisWarp, WarpedFunctionIsTheUnwarpedOneAtTheWarpedHalfAngle) {
  const auto all = test::RandomPairs(400, 902);
  for (double gamma : {0.5, 0.35, 0.8}) {
    DirectionPairs x, y;
    std::vector<std::pair<Direction, Direction>> xs, ys;
    for (Eigen::Index s = 0; s < all.size(); ++s) {
      HalfDiff hd = ToHalfDiff(all.in(s), all.out(s));
      if (hd.theta_h < 0.05) continue;
      hd.theta_h = WarpThetaH(hd.theta_h, gamma);
      Direction in, out;
      FromHalfDiff(hd, &in, &out);  // unclamped angles when below the horizon
      xs.push_back({all.in(s), all.out(s)});
      ys.push_back({in, out});
    }
    x.resize(static_cast<Eigen::Index>(xs.size()));
    y.resize(x.size());
    for (size_t k = 0; k < xs.size(); ++k) {
      x.set(static_cast<Eigen::Index>(k), xs[k].first, xs[k].second);
      y.set(static_cast<Eigen::Index>(k), ys[k].first, ys[k].second);
    }
    ASSERT_GT(x.size(), 300) << "too few pairs kept";
    for (Family f : kHalfDiffFamilies)
      for (Part part : kParts) {
        const int order = f == Family::kHalfDiffHsh ? 8 : 4;
        const auto warped = MakeBasis(f, order, part, gamma);
        const auto plain = MakeBasis(f, order, part);
        const MaxDiff d = test::MaxRelDiff(warped->Evaluate(x), plain->Evaluate(y));
        // The round trip FromHalfDiff -> ToHalfDiff moves the angles by
        // <= ~1e-15 / sin(theta_h) (theta_h >= 0.05 here: ~2e-14), which
        // functions of order <= 8 amplify by their derivative (~order^2 = 64):
        // ~1e-12; measured in the test record.
        EXPECT_LE(d.value, 1e-11) << Str(*warped) << " j=" << d.col << " " << Str(warped->index()[d.col]) << ", "
                                  << test::StrPair(x, d.row);
        test::RecordValue("max_rel_diff_" + ToString(f) + "_" + ToString(part) + "_gamma" + std::to_string(gamma),
                          d.value);
      }
  }
}

}  // namespace
}  // namespace hsh
