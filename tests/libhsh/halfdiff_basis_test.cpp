// The theta_h warp and the degree caps of the half/difference families (basis.h, halfdiff_basis.cpp)
// beyond the invariant checks basis_test runs on the warped families too
// (orthonormality under sin(u) du d omega_d, bit-exact reciprocity, prefix,
// isotropy, fast vs reference, block evaluation): gamma = 1 is today's family
// bit for bit, and a warped function at a pair is the unwarped one at the pair
// whose theta_h is the warped angle.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "hsh/basis.h"
#include "hsh/error.h"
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


// ---------------------------------------------------------------------------
// Degree caps (basis.h, DegreeCaps): p <= P in theta_d, |q| <= Q in phi_d.

namespace caps {

using hsh::DegreeCaps;

// The caps the fitter scores (model_selection.h) and edge cases: P only, Q
// only, P = 0 (no theta_d at all), Q = 0 (no phi_d harmonic).
const DegreeCaps kCaps[] = {{4, 2}, {5, 2}, {6, 4}, {2, -1}, {-1, 2}, {0, -1}, {3, 0}};

bool Within(const DegreeCaps& c, const BasisIndex& b) {
  return (c.theta_d < 0 || b.p <= c.theta_d) && (c.phi_d < 0 || std::abs(b.q) <= c.phi_d);
}

// Each kept function is the uncapped one of the same (n, m, p, q), bit for
// bit (same code path, only the list is shorter); every uncapped function
// within the caps is kept, in the uncapped order; the size is BasisSize's
// and size_at_order counts the kept functions of order <= n.
TEST(HalfDiffDegreeCaps, KeptFunctionsAreTheUncappedOnesBitForBit) {
  const auto x = test::RandomPairs(200, 907);
  for (Family f : kHalfDiffFamilies)
    for (Part part : kParts)
      for (const DegreeCaps& c : kCaps) {
        const int order = f == Family::kHalfDiffHsh ? 9 : 6;
        const auto full = MakeBasis(f, order, part, 0.5);
        const auto capped = MakeBasis(f, order, part, 0.5, c);
        const Eigen::MatrixXd vf = full->Evaluate(x), vc = capped->Evaluate(x);
        std::vector<int> prefix(order + 1, 0);
        int k = 0;
        for (int j = 0; j < full->size(); ++j) {
          const BasisIndex& b = full->index()[j];
          if (!Within(c, b)) continue;
          ASSERT_LT(k, capped->size()) << Str(*capped);
          EXPECT_EQ(capped->index()[k], b) << Str(*capped) << " function " << k;
          EXPECT_EQ((vc.col(k) - vf.col(j)).cwiseAbs().maxCoeff(), 0.0) << Str(*capped) << " function " << k;
          ++prefix[b.order()];
          ++k;
        }
        EXPECT_EQ(k, capped->size()) << Str(*capped);
        EXPECT_EQ(BasisSize(f, order, part, c), capped->size()) << Str(*capped);
        for (int n = 0, sum = 0; n <= order; ++n) {
          sum += prefix[n];
          EXPECT_EQ(capped->size_at_order(n), sum) << Str(*capped) << " order " << n;
        }
        EXPECT_EQ(capped->degree_caps(), NormalizedCaps(order, c)) << Str(*capped);
        EXPECT_NE(capped->name(), full->name()) << "the caps are part of the name";
      }
}

// Swapping u_i and u_o leaves every capped reciprocal function unchanged and
// negates every capped complement function, exactly.
TEST(HalfDiffDegreeCaps, ReciprocityIsExact) {
  const auto x = test::RandomPairs(300, 911);
  const DirectionPairs swapped = x.Swapped();
  for (Family f : kHalfDiffFamilies)
    for (Part part : kParts)
      for (const DegreeCaps& c : {DegreeCaps{4, 2}, DegreeCaps{5, 2}}) {
        const auto b = MakeBasis(f, f == Family::kHalfDiffHsh ? 14 : 6, part, 0.35, c);
        const double sign = part == Part::kReciprocal ? 1.0 : -1.0;
        const Eigen::MatrixXd v = b->Evaluate(x), vs = b->Evaluate(swapped);
        EXPECT_EQ((v - sign * vs).cwiseAbs().maxCoeff(), 0.0) << Str(*b);
      }
}

// Fast evaluation against the reference evaluators, capped: rounding only
// (the tolerance of the uncapped fast-vs-reference check, basis_test).
TEST(HalfDiffDegreeCaps, FastMatchesReference) {
  const auto x = test::RandomPairs(20, 913);
  for (Family f : kHalfDiffFamilies) {
    const auto b = MakeBasis(f, f == Family::kHalfDiffHsh ? 12 : 5, Part::kReciprocal, 0.5, {4, 2});
    const Eigen::MatrixXd v = b->Evaluate(x);
    for (int j = 0; j < b->size(); ++j)
      for (Eigen::Index s = 0; s < x.size(); ++s)
        EXPECT_NEAR(v(s, j), b->EvaluateReference(j, x.in(s), x.out(s)), 1e-9 * std::max(1.0, std::abs(v(s, j))))
            << Str(*b) << " function " << j;
  }
}

// No caps, and caps that remove nothing (P >= N, Q >= min(P, N)), are the
// uncapped family: normalised to none, same index, same values bit for bit,
// same name.
TEST(HalfDiffDegreeCaps, NoOpCapsAreTheUncappedFamily) {
  const auto x = test::RandomPairs(100, 917);
  for (Family f : kHalfDiffFamilies)
    for (const DegreeCaps& c : {DegreeCaps{}, DegreeCaps{4, -1}, DegreeCaps{9, 9}, DegreeCaps{-1, 4}, DegreeCaps{4, 4}}) {
      const auto plain = MakeBasis(f, 4, Part::kReciprocal, 0.5);
      const auto same = MakeBasis(f, 4, Part::kReciprocal, 0.5, c);
      EXPECT_FALSE(same->degree_caps().any()) << Str(*same);
      EXPECT_EQ(same->index(), plain->index()) << Str(*same);
      EXPECT_EQ((same->Evaluate(x) - plain->Evaluate(x)).cwiseAbs().maxCoeff(), 0.0) << Str(*same);
      EXPECT_EQ(same->name(), plain->name());
      EXPECT_EQ(BasisSize(f, 4, Part::kReciprocal, c), BasisSize(f, 4));
    }
  EXPECT_EQ(NormalizedCaps(6, {3, 3}), (DegreeCaps{3, -1})) << "|q| <= p <= 3 already";
  EXPECT_EQ(NormalizedCaps(6, {3, 2}), (DegreeCaps{3, 2}));
}

TEST(HalfDiffDegreeCaps, InvalidCapsThrow) {
  EXPECT_THROW(MakeBasis(Family::kIsotropicHsh, 3, Part::kReciprocal, 1.0, {2, -1}), PreconditionError);
  EXPECT_THROW(MakeBasis(Family::kHelmholtzHsh, 3, Part::kReciprocal, 1.0, {-1, 0}), PreconditionError);
  EXPECT_THROW(MakeBasis(Family::kHalfDiffHsh, 3, Part::kReciprocal, 1.0, {-2, -1}), PreconditionError);
  EXPECT_THROW(MakeBasis(Family::kHalfDiffHshAniso, 3, Part::kReciprocal, 1.0, {1, -3}), PreconditionError);
  EXPECT_NO_THROW(MakeBasis(Family::kIsotropicHsh, 3, Part::kReciprocal, 1.0, {}));
}

}  // namespace caps
}  // namespace
}  // namespace hsh
