// Single-hemisphere harmonics H_n^m (hsh.h): the CONVENTIONS check values,
// the single index, orthonormality by quadrature to kMaxOrder and agreement of
// the batch kernel with the slow reference.
#include "hsh/hsh.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "hsh/basis.h"
#include "hsh/error.h"
#include "hsh/quadrature.h"
#include "test_util.h"

namespace hsh {
namespace {

struct CheckValue {
  int n, m;
  Direction d;
  double value;
};
// CONVENTIONS.md section 2 (10 digits).
const CheckValue kCheckValues[] = {
    {1, 1, {0.5, 0.0}, 0.4529667508},
    {1, -1, {0.5, kPi / 2}, -0.4529667508},
    {2, 0, {0.3, 0.0}, 0.6636833862},
    {2, 0, {0.3, 2.1}, 0.6636833862},  // "any" phi
    {3, -2, {1.2, 0.7}, -0.5124666087},
};

TEST(Hsh, ConventionCheckValues) {
  for (const auto& c : kCheckValues) {
    const std::string where = "H_" + std::to_string(c.n) + "^" + std::to_string(c.m) +
                              " at " + test::Str(c.d);
    EXPECT_NEAR(Hsh(c.n, c.m, c.d), c.value, test::kCheckValueTol) << where;
    EXPECT_NEAR(HshReference(c.n, c.m, c.d), c.value, test::kCheckValueTol) << where;
    std::vector<double> batch(HshCount(c.n));
    HshBatch(c.n, &c.d.theta, &c.d.phi, 1, batch.data(), 1);
    EXPECT_NEAR(batch[HshIndex(c.n, c.m)], c.value, test::kCheckValueTol) << where;
  }
}

TEST(Hsh, SingleIndexRoundTrip) {
  EXPECT_EQ(HshIndex(0, 0), 0);
  EXPECT_EQ(HshIndex(1, -1), 1);
  EXPECT_EQ(HshIndex(3, 3), 15);
  EXPECT_EQ(HshCount(8), 81);
  for (int k = 0; k < HshCount(kMaxOrder); ++k) {
    int n = -1, m = 0;
    HshDegree(k, &n, &m);
    ASSERT_TRUE(n >= 0 && -n <= m && m <= n) << "k=" << k;
    ASSERT_EQ(HshIndex(n, m), k) << "k=" << k << " n=" << n << " m=" << m;
  }
}

// Values of all (order+1)^2 functions at `d`: |d| x K (row s, column k).
Eigen::MatrixXd BatchValues(int order, const std::vector<Direction>& d) {
  const int count = static_cast<int>(d.size());
  std::vector<double> theta(count), phi(count);
  for (int s = 0; s < count; ++s) theta[s] = d[s].theta, phi[s] = d[s].phi;
  Eigen::MatrixXd out(count, HshCount(order));  // column k = function k: ld = count
  HshBatch(order, theta.data(), phi.data(), count, out.data(), count);
  return out;
}

TEST(Hsh, OrthonormalByQuadratureToOrder30) {
  const int order = 30;
  const auto q = ExactHemisphereQuadrature(order);
  const Eigen::MatrixXd h = BatchValues(order, q.directions);
  const Eigen::MatrixXd g = h.transpose() * q.weights.asDiagonal() * h;
  const auto d = test::GramDeviation(g, {});
  int n1, m1, n2, m2;
  HshDegree(d.row, &n1, &m1);
  HshDegree(d.col, &n2, &m2);
  EXPECT_LE(d.value, test::kSingleGramTol)
      << "order " << order << " worst <H_" << n1 << "^" << m1 << ", H_" << n2 << "^" << m2 << ">";
  test::RecordValue("max_abs_G_minus_I_order30", d.value);
}

// Norms of all (order+1)^2 functions by an exact rule, in blocks of directions
// so that order 100 (10201 functions, 20402 nodes) needs little memory.
TEST(Hsh, FiniteWithUnitNormsAtOrders60And100) {
  for (int order : {60, kMaxOrder}) {
    const auto q = ExactHemisphereQuadrature(order);
    const int k_count = HshCount(order);
    Eigen::VectorXd norm = Eigen::VectorXd::Zero(k_count);
    constexpr int kBlock = 512;
    const int total = static_cast<int>(q.directions.size());
    for (int s0 = 0; s0 < total; s0 += kBlock) {
      const int c = std::min(kBlock, total - s0);
      const std::vector<Direction> d(q.directions.begin() + s0, q.directions.begin() + s0 + c);
      const Eigen::MatrixXd h = BatchValues(order, d);
      ASSERT_TRUE(h.allFinite()) << "order " << order << " directions " << s0 << "..";
      norm += (q.weights.segment(s0, c).asDiagonal() * h.cwiseAbs2()).colwise().sum().transpose();
    }
    Eigen::Index worst;
    const double dev = (norm.array() - 1).abs().maxCoeff(&worst);
    int n, m;
    HshDegree(static_cast<int>(worst), &n, &m);
    EXPECT_LE(dev, test::kHighOrderNormTol) << "order " << order << " worst H_" << n << "^" << m;
    test::RecordValue("max_norm_err_order" + std::to_string(order), dev);
  }
}

TEST(Hsh, BatchMatchesReferenceAndSingle) {
  const int order = 8;
  const auto d = test::RandomDirections(64, 11);
  const Eigen::MatrixXd fast = BatchValues(order, d);
  for (int k = 0; k < HshCount(order); ++k) {
    int n, m;
    HshDegree(k, &n, &m);
    for (size_t s = 0; s < d.size(); ++s) {
      const double ref = HshReference(n, m, d[s]);
      ASSERT_LE(std::abs(fast(s, k) - ref) / std::max(1.0, std::abs(ref)), test::kReferenceTol)
          << "H_" << n << "^" << m << " at " << test::Str(d[s]) << " fast=" << fast(s, k)
          << " reference=" << ref;
      ASSERT_EQ(fast(s, k), Hsh(n, m, d[s])) << "H_" << n << "^" << m << " at " << test::Str(d[s]);
    }
  }
}

// The public contract: out[k * ld + s]; padding between count and ld untouched.
TEST(Hsh, BatchHonoursLeadingDimension) {
  const int order = 3, count = 5, ld = 9;
  const auto d = test::RandomDirections(count, 5);
  const Eigen::MatrixXd ref = BatchValues(order, d);
  std::vector<double> theta, phi;
  for (const auto& x : d) theta.push_back(x.theta), phi.push_back(x.phi);
  std::vector<double> out(HshCount(order) * ld, -7.0);
  HshBatch(order, theta.data(), phi.data(), count, out.data(), ld);
  for (int k = 0; k < HshCount(order); ++k) {
    for (int s = 0; s < ld; ++s) {
      const double expected = s < count ? ref(s, k) : -7.0;
      ASSERT_EQ(out[k * ld + s], expected) << "k=" << k << " s=" << s;
    }
  }
}

TEST(Hsh, RejectsInvalidArguments) {
  const Direction d{0.3, 0.2};
  EXPECT_THROW(Hsh(1, 2, d), PreconditionError);
  EXPECT_THROW(Hsh(-1, 0, d), PreconditionError);
  EXPECT_THROW(HshReference(2, -3, d), PreconditionError);
  double out[8];
  EXPECT_THROW(HshBatch(1, &d.theta, &d.phi, 2, out, 1), PreconditionError);
  EXPECT_THROW(HshBatch(-1, &d.theta, &d.phi, 1, out, 1), PreconditionError);
}

}  // namespace
}  // namespace hsh
