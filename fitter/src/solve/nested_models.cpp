#include "internal/nested_models.h"

#include <Eigen/QR>
#include <boost/math/distributions/fisher_f.hpp>
#include <cmath>

#include "hsh/error.h"
#include "hshfit/tsqr.h"

namespace hshfit::internal {

RankRevealingFit SolveCod(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y, double rank_tolerance) {
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
  cod.setThreshold(rank_tolerance);
  cod.compute(A);
  return {static_cast<int>(cod.rank()), cod.solve(Y)};
}

namespace {

// The R factor of [A, Y] (TSQR): R11 (P x P, upper) and z = R's top right
// P x C block, so that ||A c - Y||^2 = ||R11 c - z||^2 + a constant. False
// (nothing set) when A is not tall (S <= P + C): then the direct COD.
bool TallFactor(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y, Eigen::MatrixXd* R11, Eigen::MatrixXd* z) {
  HSH_CHECK(A.rows() == Y.rows(), "design and values must have the same rows");
  const Eigen::Index P = A.cols(), C = Y.cols();
  if (A.rows() <= P + C) return false;
  const TsqrFactor f = TsqrFactorise(A, Y);
  *R11 = f.R.topLeftCorner(P, P).triangularView<Eigen::Upper>();
  *z = f.R.topRightCorner(P, C);
  return true;
}

}  // namespace

RankRevealingFit SolveCodOfTall(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y, double rank_tolerance) {
  Eigen::MatrixXd R11, z;
  if (!TallFactor(A, Y, &R11, &z)) return SolveCod(A, Y, rank_tolerance);
  return SolveCod(R11, z, rank_tolerance);
}

std::pair<RankRevealingFit, RankRevealingFit> SolveNestedCodsOfTall(const Eigen::MatrixXd& A, Eigen::Index P_small,
                                                                    const Eigen::MatrixXd& Y, double rank_tolerance) {
  HSH_CHECK(P_small >= 0 && P_small <= A.cols(), "the small model's columns are a prefix of the large one's");
  Eigen::MatrixXd R11, z;
  if (!TallFactor(A, Y, &R11, &z))
    return {SolveCod(A.leftCols(P_small), Y, rank_tolerance), SolveCod(A, Y, rank_tolerance)};
  return {SolveCod(R11.topLeftCorner(P_small, P_small), z.topRows(P_small), rank_tolerance),
          SolveCod(R11, z, rank_tolerance)};
}

double FisherUpperTail(double f, double d1, double d2) {
  if (!(f > 0)) return 1.0;
  if (!std::isfinite(f)) return 0.0;
  const boost::math::fisher_f dist(d1, d2);
  return boost::math::cdf(boost::math::complement(dist, f));
}

}  // namespace hshfit::internal
