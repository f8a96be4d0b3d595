// Reciprocal tensor bases and their complements (basis.h): one reusable set of
// invariant checks run on every family at the edge orders (orthonormality,
// reciprocity, prefix property, isotropy, fast vs reference evaluation, index
// form), plus dimension formulas, spans and error handling.
#include "hsh/basis.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "hsh/error.h"
#include "hsh/hsh.h"
#include "test_util.h"

namespace hsh {
namespace {

using test::MaxDiff;
using test::Str;

struct Case {
  Family family;
  int order;
  double warp = 1.0;  // theta_h warp gamma (half/difference families)
};

std::string CaseName(const testing::TestParamInfo<Case>& info) {
  std::string name = ToString(info.param.family) + "_order" + std::to_string(info.param.order);
  if (info.param.warp != 1.0) name += "_warp" + std::to_string(int(100 * info.param.warp + 0.5));
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}

std::vector<Case> Cases(const std::vector<int>& orders, bool warped = true) {
  std::vector<Case> cases;
  for (Family f : AllFamilies())
    for (int n : orders) cases.push_back({f, n});
  // The warped half/difference families (gamma = 1/2, MERL's spacing, and
  // 0.35): the anisotropic one to order 6 (its order-7 and 8 Grams cost
  // ~2 s each and test nothing the warp changes).
  for (double gamma : {0.5, 0.35})
    for (int n : warped ? orders : std::vector<int>{}) {
      cases.push_back({Family::kHalfDiffHsh, n, gamma});
      if (n <= 6) cases.push_back({Family::kHalfDiffHshAniso, n, gamma});
    }
  return cases;
}

constexpr Part kParts[] = {Part::kReciprocal, Part::kComplement};

// The reciprocal and complement bases of one case.
struct Pair {
  std::unique_ptr<Basis> sym, anti;
  explicit Pair(const Case& c)
      : sym(MakeBasis(c.family, c.order, Part::kReciprocal, c.warp)),
        anti(MakeBasis(c.family, c.order, Part::kComplement, c.warp)) {}
  const Basis& operator[](Part p) const { return p == Part::kReciprocal ? *sym : *anti; }
};

// "helmholtz-hsh order 3 (136 functions): j=5 (n,m,p,q)=(...)".
std::string Where(const Basis& b, Eigen::Index j) {
  return Str(b) + ": j=" + std::to_string(j) + " " + Str(b.index()[j]);
}

// Names a combined column (sym columns first, then anti).
std::string WhereCombined(const Pair& p, Eigen::Index j) {
  return j < p.sym->size() ? Where(*p.sym, j) : Where(*p.anti, j - p.sym->size());
}

// ---------------------------------------------------------------------------
// The reusable invariant checks.

// Multiply-adds above which the full Gram (rows x P^2 / 2) is replaced by a
// column sample: ~2 s of Eigen rank updates here (~15 GFMA/s). The full Gram
// then runs for every family to order 6, and for isotropic families and
// zernike-aniso to 7 (zernike-aniso order 8 took 7.5 s, helmholtz-hsh order 8
// would need 5.6e11, ~40 s; sampled, they take ~1 and ~3 s).
constexpr double kFullGramBudget = 3e10;

// G = A^T W A of [reciprocal | complement] by an exact Omega x Omega rule
// (for the halfdiff families, which are orthonormal on their (h, d) domain
// instead, an exact rule there): both orthonormal, and mutually orthogonal. The full Gram when affordable;
// otherwise every row against a column sample covering each single function
// in each role (a and b) in both parts plus random columns: a defect in any
// B_j shows up in the sampled columns it is not orthogonal to, and the full
// Gram runs at order 6 for every family.
void CheckOrthonormality(const Case& c) {
  const Pair p(c);
  const auto q = test::IsHalfDiff(c.family) ? test::ExactHalfDiffQuadrature(c.family, c.order, c.warp)
                                            : test::ExactPairQuadrature(c.order);
  const double total = p.sym->size() + p.anti->size();
  std::vector<int> cols;
  if (double(q.pairs.size()) * total * total / 2 > kFullGramBudget) {
    for (int j : test::SampleColumns(p.sym->index(), 20, 1)) cols.push_back(j);
    for (int j : test::SampleColumns(p.anti->index(), 20, 2)) cols.push_back(j + p.sym->size());
  }
  const Eigen::MatrixXd g = test::GramColumns({p.sym.get(), p.anti.get()}, q, cols);
  const MaxDiff d = test::GramDeviation(g, cols);
  const Eigen::Index col = cols.empty() ? d.col : cols[d.col];
  EXPECT_LE(d.value, test::kTensorGramTol)
      << (cols.empty() ? "full" : std::to_string(cols.size()) + "-column") << " Gram, worst <"
      << WhereCombined(p, d.row) << ", " << WhereCombined(p, col) << ">";
  test::RecordValue("max_abs_G_minus_I", d.value);
  testing::Test::RecordProperty("gram_columns", cols.empty() ? "all" : std::to_string(cols.size()));
}

// B(u_o, u_i) = B(u_i, u_o) for reciprocal functions and = -B(u_i, u_o) for
// complement functions, at random pairs (edges and u_i == u_o included).
void CheckReciprocity(const Case& c) {
  const auto x = test::RandomPairs(64, 100 + c.order);
  const DirectionPairs swapped = x.Swapped();
  for (Part part : kParts) {
    const auto b = MakeBasis(c.family, c.order, part, c.warp);
    const Eigen::MatrixXd v = b->Evaluate(x), vs = b->Evaluate(swapped);
    const MaxDiff d = test::MaxAbsDiff(part == Part::kReciprocal ? vs : Eigen::MatrixXd(-vs), v);
    const double scale = std::max(1.0, v.size() ? v.cwiseAbs().maxCoeff() : 0.0);
    EXPECT_LE(d.value, test::kReciprocityTol * scale)
        << (part == Part::kReciprocal ? "reciprocity" : "anti-reciprocity") << " of "
        << (b->size() ? Where(*b, d.col) + ", " + test::StrPair(x, d.row) : Str(*b));
    test::RecordValue("max_swap_err_" + ToString(part), d.value);
  }
}

// The order-N basis is the prefix of the order-(N+1) one: index and values.
void CheckPrefix(const Case& c) {
  const auto x = test::RandomPairs(32, 200 + c.order);
  for (Part part : kParts) {
    const auto lo = MakeBasis(c.family, c.order, part, c.warp);
    const auto hi = MakeBasis(c.family, c.order + 1, part, c.warp);
    ASSERT_EQ(hi->size_at_order(c.order), lo->size()) << Str(*lo) << " vs " << Str(*hi);
    ASSERT_EQ(lo->size_at_order(c.order), lo->size()) << Str(*lo);
    for (int n = 0; n <= c.order; ++n) {
      ASSERT_EQ(hi->size_at_order(n), lo->size_at_order(n)) << Str(*lo) << " order " << n;
    }
    for (int j = 0; j < lo->size(); ++j) {
      ASSERT_EQ(lo->index()[j], hi->index()[j]) << Where(*lo, j) << " vs " << Where(*hi, j);
    }
    const Eigen::MatrixXd vlo = lo->Evaluate(x), vhi = hi->Evaluate(x);
    // The same recurrences in the same order: identical values.
    const MaxDiff d = test::MaxAbsDiff(vhi.leftCols(lo->size()), vlo);
    EXPECT_EQ(d.value, 0.0) << (lo->size() ? Where(*lo, d.col) + ", " + test::StrPair(x, d.row)
                                           : Str(*lo));
  }
}

// Wraps an azimuth into [0, 2 pi).
double Wrap(double phi) {
  phi = std::fmod(phi, 2 * kPi);
  return phi < 0 ? phi + 2 * kPi : phi;
}

// Isotropic families: invariant under a common rotation of both azimuths and
// under the mirror (phi_i, phi_o) -> (-phi_i, -phi_o), i.e. dphi -> -dphi.
// Anisotropic ones (negative control) change under a rotation from order 1.
void CheckIsotropy(const Case& c) {
  const auto x = test::RandomPairs(48, 300 + c.order);
  double worst = 0;  // isotropic families: largest relative change
  const double tol = c.family == Family::kHalfDiffHsh ? test::kHalfDiffIsotropyTol : test::kIsotropyTol;
  for (Part part : kParts) {
    const auto b = MakeBasis(c.family, c.order, part, c.warp);
    if (b->size() == 0) continue;
    const Eigen::MatrixXd v = b->Evaluate(x);
    const double scale = std::max(1.0, v.cwiseAbs().maxCoeff());
    for (double alpha : {0.0, 0.7, 2.5, 5.9}) {
      for (bool mirror : {false, true}) {
        if (alpha == 0.0 && !mirror) continue;
        DirectionPairs y = x;
        for (Eigen::Index s = 0; s < y.size(); ++s) {
          const double si = mirror ? -1.0 : 1.0;
          y.phi_i[s] = Wrap(si * x.phi_i[s] + alpha);
          y.phi_o[s] = Wrap(si * x.phi_o[s] + alpha);
        }
        const MaxDiff d = test::MaxAbsDiff(b->Evaluate(y), v);
        const std::string what = "alpha=" + std::to_string(alpha) + (mirror ? " mirrored" : "");
        if (IsIsotropic(c.family)) {
          EXPECT_LE(d.value / scale, tol)
              << what << " " << Where(*b, d.col) << ", " << test::StrPair(x, d.row);
          worst = std::max(worst, d.value / scale);
        } else if (c.order >= 1 && !mirror) {
          EXPECT_GT(d.value, 0.1) << what << " " << Str(*b) << " looks isotropic";
        }
      }
    }
  }
  if (IsIsotropic(c.family)) test::RecordValue("max_rel_change", worst);
}

// The fast kernels against Basis::EvaluateReference (factorial formulas) for
// every function at a few pairs.
void CheckReference(const Case& c) {
  const auto x = test::RandomPairs(6, 400 + c.order);
  for (Part part : kParts) {
    const auto b = MakeBasis(c.family, c.order, part, c.warp);
    const Eigen::MatrixXd v = b->Evaluate(x);
    Eigen::MatrixXd ref(v.rows(), v.cols());
    for (int j = 0; j < b->size(); ++j)
      for (Eigen::Index s = 0; s < x.size(); ++s) ref(s, j) = b->EvaluateReference(j, x.in(s), x.out(s));
    const MaxDiff d = test::MaxRelDiff(v, ref);
    EXPECT_LE(d.value, test::kReferenceTol)
        << (b->size() ? Where(*b, d.col) + ", " + test::StrPair(x, d.row) : Str(*b));
    test::RecordValue("max_rel_err_vs_reference_" + ToString(part), d.value);
  }
}

// Single index of a single function in its family (a <= b ordering).
int SingleIndex(Family f, int n, int m) {
  return test::IsZernike(f) ? n * (n + 1) / 2 + (m + n) / 2 : HshIndex(n, m);
}

// Every index entry has the documented (n, m, p, q) form, entries are unique,
// sorted by order, and size_at_order counts them.
void CheckIndexForm(const Case& c) {
  for (Part part : kParts) {
    const auto b = MakeBasis(c.family, c.order, part, c.warp);
    const bool zernike = test::IsZernike(c.family), sym = part == Part::kReciprocal;
    std::set<std::vector<int>> seen;
    std::vector<int> per_order(c.order + 1, 0);
    for (int j = 0; j < b->size(); ++j) {
      const BasisIndex& e = b->index()[j];
      const std::string where = Where(*b, j);
      ASSERT_TRUE(0 <= e.n && e.n <= c.order && 0 <= e.p && e.p <= c.order) << where;
      ASSERT_TRUE(std::abs(e.m) <= e.n && std::abs(e.q) <= e.p) << where;
      if (zernike) {
        ASSERT_TRUE((e.n - std::abs(e.m)) % 2 == 0 && (e.p - std::abs(e.q)) % 2 == 0) << where;
      }
      if (c.family == Family::kHalfDiffHsh) {
        ASSERT_EQ(e.m, 0) << where;
        ASSERT_TRUE(e.q >= 0 && e.q % 2 == (sym ? 0 : 1)) << where;
      } else if (c.family == Family::kHalfDiffHshAniso) {
        ASSERT_EQ(std::abs(e.q) % 2, sym ? 0 : 1) << where;
      } else if (IsIsotropic(c.family)) {
        ASSERT_EQ(e.q, e.m) << where;
        ASSERT_GE(e.m, 0) << where;
        ASSERT_TRUE(sym ? e.n <= e.p : e.n < e.p) << where;
      } else {
        const int a = SingleIndex(c.family, e.n, e.m), bb = SingleIndex(c.family, e.p, e.q);
        ASSERT_TRUE(sym ? a <= bb : a < bb) << where;
      }
      if (j) {
        ASSERT_LE(b->index()[j - 1].order(), e.order()) << where << " not sorted by order";
      }
      ASSERT_TRUE(seen.insert({e.n, e.m, e.p, e.q}).second) << where << " repeated";
      per_order[e.order()]++;
    }
    int cumulative = 0;
    for (int n = 0; n <= c.order; ++n) {
      cumulative += per_order[n];
      ASSERT_EQ(b->size_at_order(n), cumulative) << Str(*b) << " size_at_order(" << n << ")";
    }
  }
}

// Evaluate on a row range into a block of a larger matrix (outer stride,
// unaligned begin, more rows than the internal chunk) equals the whole-batch
// rows, and the padding around the block is untouched.
void CheckBlockEvaluation(const Case& c) {
  const auto x = test::RandomPairs(300, 500 + c.order);
  const auto b = MakeBasis(c.family, c.order, Part::kReciprocal, c.warp);
  const Eigen::MatrixXd all = b->Evaluate(x);
  const Eigen::Index begin = 37, count = 200;
  Eigen::MatrixXd big = Eigen::MatrixXd::Constant(count + 9, b->size() + 2, -3.0);
  b->Evaluate(x, begin, count, big.block(4, 1, count, b->size()));
  const MaxDiff d = test::MaxAbsDiff(big.block(4, 1, count, b->size()), all.middleRows(begin, count));
  EXPECT_EQ(d.value, 0.0) << Where(*b, d.col) << ", " << test::StrPair(x, begin + d.row);
  Eigen::MatrixXd pad = big;
  pad.block(4, 1, count, b->size()).setConstant(-3.0);
  EXPECT_TRUE((pad.array() == -3.0).all()) << Str(*b) << " wrote outside its block";
}

// ---------------------------------------------------------------------------

class BasisInvariantTest : public testing::TestWithParam<Case> {};

TEST_P(BasisInvariantTest, OrthonormalWithOrthogonalComplement) {
  EXPECT_NO_FATAL_FAILURE(CheckOrthonormality(GetParam()));
}
TEST_P(BasisInvariantTest, ReciprocalAndAntiReciprocal) {
  EXPECT_NO_FATAL_FAILURE(CheckReciprocity(GetParam()));
}
TEST_P(BasisInvariantTest, OrderPrefix) {
  EXPECT_NO_FATAL_FAILURE(CheckPrefix(GetParam()));
}
TEST_P(BasisInvariantTest, IsotropicWhereClaimed) {
  EXPECT_NO_FATAL_FAILURE(CheckIsotropy(GetParam()));
}
TEST_P(BasisInvariantTest, FastMatchesReference) {
  EXPECT_NO_FATAL_FAILURE(CheckReference(GetParam()));
}
TEST_P(BasisInvariantTest, IndexForm) {
  EXPECT_NO_FATAL_FAILURE(CheckIndexForm(GetParam()));
}
TEST_P(BasisInvariantTest, BlockEvaluation) {
  EXPECT_NO_FATAL_FAILURE(CheckBlockEvaluation(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(EdgeOrders, BasisInvariantTest, testing::ValuesIn(Cases(test::kEdgeOrders)),
                         CaseName);

// The pointwise checks (no quadrature) at higher orders.
class BasisHighOrderTest : public testing::TestWithParam<Case> {};

TEST_P(BasisHighOrderTest, ReciprocalAndAntiReciprocal) {
  EXPECT_NO_FATAL_FAILURE(CheckReciprocity(GetParam()));
}
TEST_P(BasisHighOrderTest, OrderPrefix) {
  EXPECT_NO_FATAL_FAILURE(CheckPrefix(GetParam()));
}
TEST_P(BasisHighOrderTest, IsotropicWhereClaimed) {
  EXPECT_NO_FATAL_FAILURE(CheckIsotropy(GetParam()));
}
TEST_P(BasisHighOrderTest, IndexForm) {
  EXPECT_NO_FATAL_FAILURE(CheckIndexForm(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(HighOrders, BasisHighOrderTest, testing::ValuesIn(Cases(test::kHighOrders)),
                         CaseName);

// ---------------------------------------------------------------------------
// Spans.

// The full tensor-product space the reciprocal basis and its complement
// split: all S_a(u_i) S_b(u_o) (anisotropic), or all
// c_m Y_n^m(t_i) Y_p^m(t_o) cos(m dphi) (isotropic); orthonormal, on the
// rows of `q`, whose pairs are the tensor product of `h` with itself.
Eigen::MatrixXd TensorProductValues(const Case& c, const HemisphereQuadrature& h) {
  const bool zernike = test::IsZernike(c.family);
  const Eigen::Index nh = h.directions.size();
  if (!IsIsotropic(c.family)) {
    const Eigen::MatrixXd s = test::SingleValues(zernike, c.order, h.directions);
    Eigen::MatrixXd t(nh * nh, s.cols() * s.cols());
    for (Eigen::Index i = 0; i < nh; ++i)
      for (Eigen::Index o = 0; o < nh; ++o)
        for (Eigen::Index a = 0; a < s.cols(); ++a)
          for (Eigen::Index b = 0; b < s.cols(); ++b) t(i * nh + o, a * s.cols() + b) = s(i, a) * s(o, b);
    return t;
  }
  std::vector<test::SingleFunction> f;
  for (const auto& s : test::Singles(zernike, c.order))
    if (s.m >= 0) f.push_back(s);
  const Eigen::MatrixXd y = test::PolarValues(zernike, c.order, f, h.directions);
  std::vector<std::pair<int, int>> cols;  // (j, k) with equal m
  for (size_t j = 0; j < f.size(); ++j)
    for (size_t k = 0; k < f.size(); ++k)
      if (f[j].m == f[k].m) cols.push_back({int(j), int(k)});
  Eigen::MatrixXd t(nh * nh, cols.size());
  for (Eigen::Index i = 0; i < nh; ++i) {
    for (Eigen::Index o = 0; o < nh; ++o) {
      const double dphi = h.directions[o].phi - h.directions[i].phi;
      for (size_t col = 0; col < cols.size(); ++col) {
        const int m = f[cols[col].first].m;
        const double cm = m == 0 ? 1.0 : std::sqrt(2.0);
        t(i * nh + o, col) = cm * y(i, cols[col].first) * y(o, cols[col].second) * std::cos(m * dphi);
      }
    }
  }
  return t;
}

class BasisSpanTest : public testing::TestWithParam<Case> {};

// Reciprocal + complement = the whole tensor-product space: as many functions
// (K^2 for anisotropic families), and projecting each tensor-product function
// onto them keeps its norm (C = A^T W T is orthogonal).
// (The halfdiff families: their tensor product in (h, d) is by definition the
// union of even and odd q, and the orthonormality check covers it; see also
// halfdiff_aniso_test.)
TEST_P(BasisSpanTest, ReciprocalPlusComplementSpanTheTensorProduct) {
  const Case c = GetParam();
  if (test::IsHalfDiff(c.family)) GTEST_SKIP() << "not a tensor product on Omega x Omega";
  const Pair p(c);
  const auto h = ExactHemisphereQuadrature(c.order);
  const auto q = MakePairQuadrature(h, h);
  const Eigen::MatrixXd t = TensorProductValues(c, h);
  if (!IsIsotropic(c.family)) {
    const int k = static_cast<int>(test::Singles(test::IsZernike(c.family), c.order).size());
    EXPECT_EQ(p.sym->size() + p.anti->size(), k * k) << Str(*p.sym);
  }
  ASSERT_EQ(p.sym->size() + p.anti->size(), t.cols()) << Str(*p.sym);
  Eigen::MatrixXd a(q.pairs.size(), t.cols());
  a << p.sym->Evaluate(q.pairs), p.anti->Evaluate(q.pairs);
  const Eigen::MatrixXd coef = a.transpose() * q.weights.asDiagonal() * t;
  const MaxDiff d = test::GramDeviation(coef.transpose() * coef, {});
  EXPECT_LE(d.value, test::kTensorGramTol) << Str(*p.sym) << " tensor function " << d.row << " x " << d.col;
  test::RecordValue("max_abs_CtC_minus_I", d.value);
}

// Isotropic families are subspaces of their anisotropic counterparts (both
// parts): projecting onto the anisotropic basis keeps every norm. (Not
// halfdiff-hsh: its functions are not polynomials in the (u_i, u_o) angles.)
TEST_P(BasisSpanTest, IsotropicIsSubspaceOfAnisotropic) {
  const Case c = GetParam();
  if (!IsIsotropic(c.family) || c.family == Family::kHalfDiffHsh) return;
  const Family aniso = test::IsZernike(c.family) ? Family::kZernikeAniso : Family::kHelmholtzHsh;
  const auto q = test::ExactPairQuadrature(c.order);
  for (Part part : kParts) {
    const auto iso = MakeBasis(c.family, c.order, part, c.warp), big = MakeBasis(aniso, c.order, part);
    const Eigen::MatrixXd coef = big->Evaluate(q.pairs).transpose() * q.weights.asDiagonal() *
                                 iso->Evaluate(q.pairs);
    const Eigen::VectorXd norm2 = coef.colwise().squaredNorm();
    Eigen::Index j = 0;
    const double dev = iso->size() ? (norm2.array() - 1).abs().maxCoeff(&j) : 0.0;
    EXPECT_LE(dev, test::kTensorGramTol) << (iso->size() ? Where(*iso, j) : Str(*iso)) << " in " << Str(*big);
    test::RecordValue("max_norm_loss_" + ToString(part), dev);
  }
}

INSTANTIATE_TEST_SUITE_P(LowOrders, BasisSpanTest, testing::ValuesIn(Cases({0, 1, 2, 3}, false)), CaseName);

// ---------------------------------------------------------------------------
// Dimensions, high orders, errors.

TEST(Basis, DimensionFormulas) {
  for (int n : {0, 1, 2, 3, 7, 8, 15, 16}) {
    const long long k = (n + 1) * (n + 1);
    const long long iso = (n + 1) * (n + 2) * (n + 3) / 6;
    EXPECT_EQ(BasisSize(Family::kHelmholtzHsh, n), k * (k + 1) / 2) << "order " << n;
    EXPECT_EQ(BasisSize(Family::kHelmholtzHsh, n, Part::kComplement), k * (k - 1) / 2) << "order " << n;
    EXPECT_EQ(BasisSize(Family::kIsotropicHsh, n), iso) << "order " << n;
    EXPECT_EQ(BasisSize(Family::kIsotropicHsh, n, Part::kComplement), n * (n + 1) * (n + 2) / 6)
        << "order " << n;
    // Zernike: K = (N+1)(N+2)/2 single functions.
    const long long kz = (n + 1) * (n + 2) / 2;
    EXPECT_EQ(BasisSize(Family::kZernikeAniso, n), kz * (kz + 1) / 2) << "order " << n;
    // halfdiff-hsh: (N+1) sum_p (floor(p/2)+1) even q, (N+1) sum_p ceil(p/2) odd q.
    long long even = 0, odd = 0;
    for (int p = 0; p <= n; ++p) even += p / 2 + 1, odd += (p + 1) / 2;
    EXPECT_EQ(BasisSize(Family::kHalfDiffHsh, n), (n + 1) * even) << "order " << n;
    EXPECT_EQ(BasisSize(Family::kHalfDiffHsh, n, Part::kComplement), (n + 1) * odd) << "order " << n;
    // halfdiff-hsh-aniso: K sum_p #{q even, |q| <= p}, K sum_p #{q odd}.
    long long even_a = 0, odd_a = 0;
    for (int p = 0; p <= n; ++p) even_a += p % 2 ? p : p + 1, odd_a += p % 2 ? p + 1 : p;
    EXPECT_EQ(BasisSize(Family::kHalfDiffHshAniso, n), k * even_a) << "order " << n;
    EXPECT_EQ(BasisSize(Family::kHalfDiffHshAniso, n, Part::kComplement), k * odd_a) << "order " << n;
    for (Family f : AllFamilies()) {
      for (Part part : kParts) {
        EXPECT_EQ(BasisSize(f, n, part), MakeBasis(f, n, part)->size())
            << ToString(f) << " " << ToString(part) << " order " << n;
      }
    }
  }
}

TEST(Basis, HighOrdersAreFinite) {
  const auto x = test::RandomPairs(4, 600);
  const Case cases[] = {{Family::kIsotropicHsh, kMaxOrder},
                        {Family::kZernikeIso, kMaxOrder},
                        {Family::kZernikeAniso, 60},
                        {Family::kHelmholtzHsh, 30},
                        {Family::kHalfDiffHsh, kMaxOrder},
                        {Family::kHalfDiffHshAniso, 30}};
  for (const Case& c : cases) {
    const auto b = MakeBasis(c.family, c.order);
    EXPECT_TRUE(b->Evaluate(x).allFinite()) << Str(*b);
  }
}

TEST(Basis, Errors) {
  for (Family f : AllFamilies()) {
    EXPECT_THROW(MakeBasis(f, -1), PreconditionError) << ToString(f);
    EXPECT_THROW(MakeBasis(f, kMaxOrder + 1), PreconditionError) << ToString(f);
    EXPECT_THROW(MakeBasis(f, -1, Part::kComplement), PreconditionError) << ToString(f);
  }
  EXPECT_THROW(FamilyFromString("nope"), Error);
  // theta_h warp: (0, 1] only, and only for the half/difference families.
  for (Family f : AllFamilies()) {
    for (double bad : {0.0, -0.5, 1.5, std::nan("")})
      EXPECT_THROW(MakeBasis(f, 2, Part::kReciprocal, bad), PreconditionError) << ToString(f) << " warp " << bad;
    if (IsHalfDiff(f)) {
      EXPECT_EQ(MakeBasis(f, 2, Part::kComplement, 0.5)->theta_h_warp(), 0.5) << ToString(f);
    } else {
      EXPECT_THROW(MakeBasis(f, 2, Part::kReciprocal, 0.5), PreconditionError) << ToString(f);
      EXPECT_EQ(MakeBasis(f, 2, Part::kReciprocal, 1.0)->theta_h_warp(), 1.0) << ToString(f);
    }
  }
  const auto b = MakeBasis(Family::kIsotropicHsh, 2);
  const auto x = test::RandomPairs(10, 700);
  Eigen::MatrixXd wrong_cols(10, b->size() + 1), wrong_rows(9, b->size()), ok(5, b->size());
  EXPECT_THROW(b->Evaluate(x, 0, 10, wrong_cols), PreconditionError);
  EXPECT_THROW(b->Evaluate(x, 0, 10, wrong_rows), PreconditionError);
  EXPECT_THROW(b->Evaluate(x, 6, 5, ok), PreconditionError);  // rows past the end
  EXPECT_THROW(b->Evaluate(x, -1, 5, ok), PreconditionError);
  EXPECT_THROW(b->size_at_order(3), PreconditionError);
}

TEST(Basis, Names) {
  EXPECT_EQ(MakeBasis(Family::kIsotropicHsh, 4)->name(), "isotropic-hsh order 4 (35 functions)");
  EXPECT_EQ(MakeBasis(Family::kHelmholtzHsh, 1, Part::kComplement)->name(),
            "helmholtz-hsh complement order 1 (6 functions)");
  EXPECT_EQ(MakeBasis(Family::kHalfDiffHsh, 1, Part::kReciprocal, 0.5)->name(),
            "halfdiff-hsh order 1 (4 functions) warp 0.5");
}

}  // namespace
}  // namespace hsh
