// The values of a model at many pairs in cache-sized blocks
// (internal/basis_values.h) against the plain design matrix times the
// coefficients.
#include "internal/basis_values.h"

#include <gtest/gtest.h>

#include <random>

#include "fit_test_util.h"
#include "hsh/error.h"
#include "hshfit/design_matrix.h"

namespace hshfit {
namespace {

// Every size around the block and thread boundaries (one row, a partial
// block, exact blocks, one thread below 512 rows, two threads with uneven
// halves, many blocks), one and three columns, an isotropic and an
// anisotropic half-diff basis.
TEST(BasisValues, EqualsTheDesignMatrixTimesTheCoefficients) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss;
  for (const auto& [family, order] : {std::pair{hsh::Family::kIsotropicHsh, 6}, std::pair{hsh::Family::kHalfDiffHsh, 5}}) {
    const auto basis = hsh::MakeBasis(family, order);
    for (const Eigen::Index n : {1, 127, 128, 129, 300, 1001, 5000}) {
      const hsh::DirectionPairs x = testing::UniformPairs(n, 17 + static_cast<std::uint64_t>(n));
      for (const int C : {1, 3}) {
        Eigen::MatrixXd c(basis->size(), C);
        for (Eigen::Index k = 0; k < c.size(); ++k) c.data()[k] = gauss(rng);
        const Eigen::MatrixXd D = BuildDesignMatrix(*basis, x);
        const Eigen::MatrixXd want = D * c;
        const Eigen::MatrixXd got = internal::BasisValues(*basis, x, c);
        ASSERT_EQ(got.rows(), n);
        ASSERT_EQ(got.cols(), C);
        // The same basis kernel and the same K-term sum per row: they may
        // differ only in the order or fusing (FMA) of its roundings, at most
        // ~K ulp of sum_j |D_sj c_j| (K <= 84 here: ~2e-14 of it); 1e-13
        // leaves room for that, and a wrong row, column or block is off by
        // the order of the scale itself.
        const Eigen::MatrixXd scale = D.cwiseAbs() * c.cwiseAbs();
        for (Eigen::Index s = 0; s < n; ++s)
          for (int ch = 0; ch < C; ++ch)
            ASSERT_LE(std::abs(got(s, ch) - want(s, ch)), 1e-13 * scale(s, ch))
                << "family " << static_cast<int>(family) << ", n " << n << ", row " << s << ", column " << ch;
      }
    }
  }
}

TEST(BasisValues, RejectsCoefficientsOfAnotherSize) {
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 3);
  EXPECT_THROW(internal::BasisValues(*basis, testing::UniformPairs(10, 1), Eigen::MatrixXd::Zero(basis->size() + 1, 1)),
               hsh::PreconditionError);
}

}  // namespace
}  // namespace hshfit
