// The anisotropic half/difference family halfdiff-hsh-aniso (basis.h): what
// is specific to it beyond the invariant checks every family runs in
// basis_test (orthonormality on its (h, d) domain, reciprocity, prefix,
// reference, index form, block evaluation): known values from the HSH check
// values, bit-exact reciprocity, orthonormality at low orders with the full
// Gram, the isotropic family halfdiff-hsh as a subspace, reciprocal +
// complement = every product H_n^m(h) H_p^q(d), and a real phi_h dependence.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <vector>

#include "hsh/basis.h"
#include "hsh/halfdiff.h"
#include "hsh/hsh.h"
#include "test_util.h"

namespace hsh {
namespace {

using test::MaxDiff;
using test::Str;

constexpr Family kAniso = Family::kHalfDiffHshAniso;
constexpr Part kParts[] = {Part::kReciprocal, Part::kComplement};

using Key = std::tuple<int, int, int, int>;
Key KeyOf(const BasisIndex& b) { return {b.n, b.m, b.p, b.q}; }

// Column of each (n, m, p, q) in `b`.
std::map<Key, int> Columns(const Basis& b) {
  std::map<Key, int> where;
  for (int j = 0; j < b.size(); ++j) where[KeyOf(b.index()[j])] = j;
  return where;
}

// Pairs built from chosen half/difference angles reproduce the CONVENTIONS 2
// check values: D_{nm,pq} = H_n^m(h) H_p^q(d) with H_0^0 = 1 / sqrt(2 pi).
TEST(HalfDiffAniso, CheckValuesAsProducts) {
  struct Known {
    HalfDiff hd;
    BasisIndex index;
    double value;  // H_n^m(theta_h, phi_h) H_p^q(theta_d, phi_d)
  };
  const double h00 = 1 / std::sqrt(2 * kPi);
  // Chosen so that both directions stay above the horizon.
  const Known known[] = {
      {{0.5, 0.0, 0.3, 1.0}, {1, 1, 2, 0}, 0.4529667508 * 0.6636833862},
      {{0.3, 2.0, 0.5, kPi / 2}, {2, 0, 1, -1}, 0.6636833862 * -0.4529667508},
      {{0.1, 0.7, 1.2, 0.7}, {0, 0, 3, -2}, h00 * -0.5124666087},
      {{0.3, 0.7, 0.3, 0.4}, {2, 0, 2, 0}, 0.6636833862 * 0.6636833862},
  };
  for (const Known& k : known) {
    Direction in, out;
    ASSERT_TRUE(FromHalfDiff(k.hd, &in, &out)) << Str(k.index);
    const int order = std::max(k.index.n, k.index.p);
    const Part part = std::abs(k.index.q) % 2 ? Part::kComplement : Part::kReciprocal;
    const auto b = MakeBasis(kAniso, order, part);
    const auto col = Columns(*b);
    ASSERT_EQ(col.count(KeyOf(k.index)), 1u) << Str(k.index);
    const int j = col.at(KeyOf(k.index));
    DirectionPairs x(1);
    x.set(0, in, out);
    // A product of two check values (10 digits each, half a unit each) and
    // factors <= 0.67: 2 kCheckValueTol; the round trip through (u_i, u_o)
    // moves the angles by ~1e-15.
    const double tol = 2 * test::kCheckValueTol;
    EXPECT_NEAR(b->Evaluate(x)(0, j), k.value, tol) << Str(k.index) << " " << Str(in) << Str(out);
    EXPECT_NEAR(b->EvaluateReference(j, in, out), k.value, tol) << Str(k.index);
  }
}

// Both orders of a pair are evaluated from one canonical pair: swapping u_i
// and u_o gives identical values (reciprocal) and exactly negated ones
// (complement), which vanish at u_i == u_o (theta_d = 0, odd q != 0).
TEST(HalfDiffAniso, BitExactReciprocityAndAntiReciprocity) {
  for (int order : {1, 2, 5, 9}) {
    const auto x = test::RandomPairs(200, 40 + order);
    const DirectionPairs swapped = x.Swapped();
    for (Part part : kParts) {
      const auto b = MakeBasis(kAniso, order, part);
      const Eigen::MatrixXd v = b->Evaluate(x), vs = b->Evaluate(swapped);
      const MaxDiff d = test::MaxAbsDiff(part == Part::kReciprocal ? vs : Eigen::MatrixXd(-vs), v);
      EXPECT_EQ(d.value, 0.0) << Str(*b) << " " << Str(b->index()[d.col]) << ", " << test::StrPair(x, d.row);
      if (part == Part::kComplement) {
        // RandomPairs sets u_o = u_i for pair 2.
        EXPECT_EQ(v.row(2).cwiseAbs().maxCoeff(), 0.0) << Str(*b) << " at u_i == u_o";
      }
    }
  }
}

// Full Gram of [reciprocal | complement] on the (h, d) domain by an exact
// rule (d omega_h d omega_d), orders 0..5 (625 + 1296 functions at most):
// the invariant suite samples columns above order 6.
TEST(HalfDiffAniso, OrthonormalOnTheHalfDiffDomain) {
  for (int order = 0; order <= 5; ++order) {
    const auto sym = MakeBasis(kAniso, order, Part::kReciprocal);
    const auto anti = MakeBasis(kAniso, order, Part::kComplement);
    const auto q = test::ExactHalfDiffAnisoQuadrature(order);
    const Eigen::MatrixXd g = test::GramColumns({sym.get(), anti.get()}, q, {});
    const MaxDiff d = test::GramDeviation(g, {});
    // kTensorGramTol (sums of <= 1.5e4 products of values <= ~3; the nodes
    // are mapped to (u_i, u_o) and back, which moves phi_h, phi_d by ~1e-15 /
    // sin(theta_h), theta_h >= 0.18 at order 5).
    EXPECT_LE(d.value, test::kTensorGramTol) << Str(*sym) << " worst (" << d.row << ", " << d.col << ")";
    test::RecordValue("max_abs_G_minus_I_order" + std::to_string(order), d.value);
  }
}

// The isotropic family is the m = 0, q >= 0 subspace, function by function:
// D_npq(halfdiff-hsh) = sqrt(2 pi) D_{n0,pq}(halfdiff-hsh-aniso), both parts.
TEST(HalfDiffAniso, ContainsTheIsotropicFamily) {
  const auto x = test::RandomPairs(300, 51);
  for (int order : {0, 1, 3, 6, 8}) {
    for (Part part : kParts) {
      const auto iso = MakeBasis(Family::kHalfDiffHsh, order, part);
      const auto aniso = MakeBasis(kAniso, order, part);
      const auto col = Columns(*aniso);
      const Eigen::MatrixXd vi = iso->Evaluate(x), va = aniso->Evaluate(x);
      Eigen::MatrixXd picked(vi.rows(), vi.cols());
      for (int j = 0; j < iso->size(); ++j) {
        const auto it = col.find(KeyOf(iso->index()[j]));
        ASSERT_NE(it, col.end()) << Str(iso->index()[j]) << " missing from " << Str(*aniso);
        picked.col(j) = std::sqrt(2 * kPi) * va.col(it->second);
      }
      // The same Legendre and Chebyshev tables combined with a different
      // order of (exact up to rounding) products: a few eps relative;
      // measured <= 4.5e-16 (orders 0..8).
      const MaxDiff d = test::MaxRelDiff(picked, vi);
      EXPECT_LE(d.value, 1e-14) << Str(*iso) << " "
                                << (iso->size() ? Str(iso->index()[d.col]) + ", " + test::StrPair(x, d.row) : "");
      test::RecordValue("max_rel_diff_order" + std::to_string(order) + "_" + ToString(part), d.value);
    }
  }
  // And least squares: data in the isotropic span (random coefficients, 2000
  // uniform pairs above the horizon) is fitted by the anisotropic basis of
  // the same order with the same predictions at fresh pairs.
  const int order = 3;
  const auto iso = MakeBasis(Family::kHalfDiffHsh, order);
  const auto aniso = MakeBasis(kAniso, order);
  Eigen::VectorXd c(iso->size());
  for (int j = 0; j < iso->size(); ++j) c[j] = std::cos(0.3 + 1.7 * j);
  const auto train = test::RandomPairs(2000, 52), fresh = test::RandomPairs(500, 53);
  const Eigen::MatrixXd a = aniso->Evaluate(train);
  const Eigen::VectorXd coef = a.colPivHouseholderQr().solve(iso->Evaluate(train) * c);
  const Eigen::VectorXd want = iso->Evaluate(fresh) * c, got = aniso->Evaluate(fresh) * coef;
  const double err = (got - want).cwiseAbs().maxCoeff() / want.cwiseAbs().maxCoeff();
  // Exact data: the error is ~eps times the condition of the 128-column
  // design (halfdiff-hsh's alone is 3.5e2 at order 3, docs/HALFDIFF.md);
  // measured 7e-16.
  EXPECT_LE(err, 1e-11);
  test::RecordValue("refit_max_rel_err", err);
}

// Reciprocal + complement = every product H_n^m(h) H_p^q(d), n, p <= N,
// |m| <= n, |q| <= p, exactly once; each column equals the product of the
// public single HSH at the half/difference angles of the pair.
TEST(HalfDiffAniso, ReciprocalPlusComplementIsTheFullProductSet) {
  const auto x = test::RandomPairs(40, 61);
  for (int order : {0, 1, 2, 4, 7}) {
    std::set<Key> all;
    for (Part part : kParts) {
      const auto b = MakeBasis(kAniso, order, part);
      const Eigen::MatrixXd v = b->Evaluate(x);
      Eigen::MatrixXd want(v.rows(), v.cols());
      for (Eigen::Index s = 0; s < x.size(); ++s) {
        // Canonical order only matters for the sign of odd q: take the pair
        // as Evaluate does (theta, then phi).
        Direction in = x.in(s), out = x.out(s);
        double sign = 1.0;
        if (out.theta < in.theta || (out.theta == in.theta && out.phi < in.phi)) {
          std::swap(in, out);
          sign = part == Part::kComplement ? -1.0 : 1.0;
        }
        const HalfDiff hd = ToHalfDiff(in, out);
        for (int j = 0; j < b->size(); ++j) {
          const BasisIndex& e = b->index()[j];
          want(s, j) = sign * Hsh(e.n, e.m, {hd.theta_h, hd.phi_h}) * Hsh(e.p, e.q, {hd.theta_d, hd.phi_d});
        }
      }
      // The same tables through the same recurrences, one product: exact up
      // to the rounding of that product (1 ulp); measured 0.
      const MaxDiff d = test::MaxRelDiff(v, want);
      EXPECT_LE(d.value, 1e-15) << Str(*b) << (b->size() ? " " + Str(b->index()[d.col]) : "");
      test::RecordValue("max_rel_diff_order" + std::to_string(order) + "_" + ToString(part), d.value);
      for (const BasisIndex& e : b->index()) {
        EXPECT_TRUE(all.insert(KeyOf(e)).second) << Str(e) << " in both parts";
      }
    }
    const long long singles = (order + 1) * (order + 1);
    EXPECT_EQ(static_cast<long long>(all.size()), singles * singles) << "order " << order;
    for (int n = 0; n <= order; ++n)
      for (int m = -n; m <= n; ++m)
        for (int p = 0; p <= order; ++p)
          for (int q = -p; q <= p; ++q) EXPECT_EQ(all.count({n, m, p, q}), 1u) << n << m << p << q;
  }
}

// phi_h matters: a common rotation of both azimuths by alpha leaves
// theta_h, theta_d and phi_d unchanged and adds alpha to phi_h, so (eq. 5
// signs, m > 0) the functions transform as
//   D_{n,m}(alpha)  = cos(m alpha) D_{n,m} - (-1)^m sin(m alpha) D_{n,-m},
//   D_{n,-m}(alpha) = cos(m alpha) D_{n,-m} + (-1)^m sin(m alpha) D_{n,m}
// (p, q fixed): m = 0 functions are invariant and every m != 0 one changes.
TEST(HalfDiffAniso, DependsOnPhiH) {
  const int order = 4;
  const auto x = test::RandomPairs(64, 71);
  for (Part part : kParts) {
    const auto b = MakeBasis(kAniso, order, part);
    const auto col = Columns(*b);
    const Eigen::MatrixXd v = b->Evaluate(x);
    const double scale = std::max(1.0, v.cwiseAbs().maxCoeff());
    std::vector<double> change(b->size(), 0.0);
    double worst = 0;
    for (double alpha : {0.4, 1.1, 2.1}) {
      DirectionPairs y = x;
      for (Eigen::Index s = 0; s < y.size(); ++s) {
        y.phi_i[s] = std::fmod(x.phi_i[s] + alpha, 2 * kPi);
        y.phi_o[s] = std::fmod(x.phi_o[s] + alpha, 2 * kPi);
      }
      const Eigen::MatrixXd w = b->Evaluate(y);
      for (int j = 0; j < b->size(); ++j) {
        const BasisIndex& e = b->index()[j];
        const int am = std::abs(e.m);
        Eigen::VectorXd want = v.col(j);
        if (am) {
          const int partner = col.at({e.n, -e.m, e.p, e.q});
          const double sign = (am % 2 ? -1.0 : 1.0) * (e.m > 0 ? -1.0 : 1.0);
          want = std::cos(am * alpha) * v.col(j) + sign * std::sin(am * alpha) * v.col(partner);
        }
        const double err = (w.col(j) - want).cwiseAbs().maxCoeff() / scale;
        worst = std::max(worst, err);
        // As halfdiff-hsh's isotropy (kHalfDiffIsotropyTol: the rotation's
        // rounding amplified by the condition of phi_d, ~1 / sin(theta_h)).
        EXPECT_LE(err, test::kHalfDiffIsotropyTol) << Str(e) << " alpha " << alpha;
        change[j] = std::max(change[j], (w.col(j) - v.col(j)).cwiseAbs().maxCoeff());
      }
    }
    double least = 1e300;
    for (int j = 0; j < b->size(); ++j) {
      // |H_n^m| reaches O(0.1) somewhere among 64 pairs, and one of the
      // three rotations changes cos(m phi_h) by 2 |sin(m alpha / 2)| >= 1.4
      // for every m <= 4: a change >= 0.02 (measured >= 0.47).
      if (b->index()[j].m == 0) continue;
      EXPECT_GT(change[j], 0.02) << Str(b->index()[j]) << " does not depend on phi_h";
      least = std::min(least, change[j]);
    }
    test::RecordValue("max_rotation_law_err_" + ToString(part), worst);
    test::RecordValue("min_change_" + ToString(part), least);
  }
}

// The dimensions the brief asks for (orders 1..6) and the closed forms.
TEST(HalfDiffAniso, Sizes) {
  const int sym[] = {1, 8, 45, 128, 325, 648, 1225};
  const int anti[] = {0, 8, 36, 128, 300, 648, 1176};
  for (int n = 0; n <= 6; ++n) {
    EXPECT_EQ(BasisSize(kAniso, n), sym[n]) << "order " << n;
    EXPECT_EQ(BasisSize(kAniso, n, Part::kComplement), anti[n]) << "order " << n;
    EXPECT_EQ(MakeBasis(kAniso, n)->size(), sym[n]) << "order " << n;
    EXPECT_EQ(sym[n] + anti[n], (n + 1) * (n + 1) * (n + 1) * (n + 1)) << "order " << n;
  }
  // Order 4 fits model selection's default cap of 600 coefficients, 5 not.
  EXPECT_LE(BasisSize(kAniso, 4), 600);
  EXPECT_GT(BasisSize(kAniso, 5), 600);
  EXPECT_EQ(MakeBasis(kAniso, 2, Part::kComplement)->name(), "halfdiff-hsh-aniso complement order 2 (36 functions)");
}

}  // namespace
}  // namespace hsh
