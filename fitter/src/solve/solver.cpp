#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <Eigen/SparseQR>
#include <Eigen/OrderingMethods>

#include "internal/enum_names.h"
#include "hsh/error.h"
#include "hshfit/solver.h"
#include "hshfit/tsqr.h"
#include "internal/normal_matrix.h"
#include "internal/solver_internal.h"

namespace hshfit {
namespace {

constexpr internal::EnumName<Solver> kSolvers[] = {
    {Solver::kAuto, "auto"},
    {Solver::kQr, "qr"},
    {Solver::kColPivQr, "colpiv-qr"},
    {Solver::kCod, "cod"},
    {Solver::kLlt, "llt"},
    {Solver::kLdlt, "ldlt"},
    {Solver::kSvd, "svd"},
    {Solver::kCeresDenseQr, "ceres-dense-qr"},
    {Solver::kCeresSparseNormalCholesky, "ceres-sparse-normal-cholesky"},
    {Solver::kCeresCgnr, "ceres-cgnr"},
    {Solver::kLsqr, "lsqr"},
    {Solver::kSparseQr, "sparse-qr"},
    {Solver::kTsqr, "tsqr"},
};
constexpr internal::EnumName<Loss> kLosses[] = {{Loss::kNone, "none"}, {Loss::kHuber, "huber"}, {Loss::kCauchy, "cauchy"}};

// [A; diag(sqrt(penalty))] and [Y; 0], dropping zero-penalty rows.
void Augment(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y, const Eigen::VectorXd& penalty,
             Eigen::MatrixXd* Aa, Eigen::MatrixXd* Ya) {
  const Eigen::Index P = A.cols();
  Eigen::Index extra = 0;
  for (Eigen::Index j = 0; j < penalty.size(); ++j) extra += penalty[j] > 0;
  if (extra == 0) {
    *Aa = A;
    *Ya = Y;
    return;
  }
  Aa->setZero(A.rows() + extra, P);
  Ya->setZero(A.rows() + extra, Y.cols());
  Aa->topRows(A.rows()) = A;
  Ya->topRows(A.rows()) = Y;
  Eigen::Index r = A.rows();
  for (Eigen::Index j = 0; j < P; ++j)
    if (penalty[j] > 0) (*Aa)(r++, j) = std::sqrt(penalty[j]);
}

void CheckShapes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y, const Eigen::VectorXd& penalty) {
  HSH_CHECK(A.rows() == Y.rows(), "design matrix and values have different row counts");
  HSH_CHECK(penalty.size() == 0 || penalty.size() == A.cols(), "penalty must have P entries");
  if (A.rows() == 0 || A.cols() == 0) throw hsh::Error("empty least-squares problem");
}

Solution SolveSparseQr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y, const Eigen::VectorXd& pen,
                       const SolverOptions& options) {
  Eigen::MatrixXd Aa, Ya;
  Augment(A, Y, pen, &Aa, &Ya);
  // Structural zeros: entries exactly zero or below 1e-300 (underflow) are dropped.
  Eigen::SparseMatrix<double> S = Aa.sparseView(0.0, 1e-300);
  S.makeCompressed();
  Eigen::SparseQR<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> qr;
  qr.setPivotThreshold(options.rcond);
  qr.compute(S);
  if (qr.info() != Eigen::Success) throw hsh::Error("sparse QR factorisation failed");
  Solution sol;
  sol.coefficients = qr.solve(Ya);
  sol.rank = static_cast<int>(qr.rank());
  return sol;
}

}  // namespace

std::string ToString(Solver s) { return internal::EnumToString(kSolvers, s, "solver"); }

Solver SolverFromString(const std::string& name) { return internal::EnumFromString(kSolvers, name, "solver"); }

std::vector<Solver> AllSolvers() { return internal::AllEnumValues(kSolvers); }

bool IsRankRevealing(Solver s) {
  return s == Solver::kColPivQr || s == Solver::kCod || s == Solver::kSvd || s == Solver::kSparseQr;
}

bool UsesNormalEquations(Solver s) { return s == Solver::kLlt || s == Solver::kLdlt; }

std::string ToString(Loss l) { return internal::EnumToString(kLosses, l, "loss"); }

Loss LossFromString(const std::string& name) { return internal::EnumFromString(kLosses, name, "loss"); }

Solution SolveNormalEquations(const Eigen::MatrixXd& G, const Eigen::MatrixXd& B,
                              const Eigen::VectorXd& penalty, Solver solver) {
  HSH_CHECK(UsesNormalEquations(solver), "SolveNormalEquations needs solver llt or ldlt");
  HSH_CHECK(G.rows() == G.cols() && G.rows() == B.rows(), "normal matrix and right-hand side shapes");
  HSH_CHECK(penalty.size() == 0 || penalty.size() == G.rows(), "penalty must have P entries");
  if (G.rows() == 0) throw hsh::Error("empty least-squares problem");
  Eigen::MatrixXd N = G;
  if (penalty.size()) N.diagonal() += penalty;
  const bool llt = solver == Solver::kLlt;
  // llt refuses a rank-deficient N (its documented contract); ldlt falls
  // back to the minimum-norm solution and says so.
  internal::NormalSolution ns = internal::SolveNormalMatrix(
      N, B, llt ? internal::Factorisation::kLlt : internal::Factorisation::kLdlt, !llt);
  const std::string deficient = "the normal matrix A^T A + diag(penalty) (P = " + std::to_string(G.rows()) +
                                ") is numerically rank deficient: " + ns.check.Describe();
  if (llt && !ns.check.full_rank)
    throw hsh::Error("solver llt: " + deficient +
                     "; its coefficients are not determined by the data. Give a positive penalty (FitOptions: "
                     "lambda > 0, lambda_rule gcv or cv, regulariser smoothness), or a rank-revealing solver "
                     "(SolverOptions::solver cod or svd; ldlt falls back to the minimum-norm solution)");
  Solution sol;
  sol.coefficients = std::move(ns.x);
  sol.rank = ns.rank;
  if (ns.fallback)
    sol.warning = "solver ldlt: " + deficient + "; solved by the minimum-norm eigen pseudo-inverse instead (rank " +
                  std::to_string(ns.rank) + " of " + std::to_string(G.rows()) +
                  "): the coefficients of the undetermined directions are set to zero, not fitted";
  return sol;
}

Solution SolveLeastSquares(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y,
                           const Eigen::VectorXd& penalty_in, const SolverOptions& options) {
  CheckShapes(A, Y, penalty_in);
  const Eigen::VectorXd penalty =
      penalty_in.size() ? penalty_in : Eigen::VectorXd::Zero(A.cols()).eval();
  switch (options.solver) {
    case Solver::kLlt:
    case Solver::kLdlt: {
      Eigen::MatrixXd G(A.cols(), A.cols());
      G.setZero();
      G.selfadjointView<Eigen::Lower>().rankUpdate(A.transpose());
      G.triangularView<Eigen::StrictlyUpper>() = G.transpose();
      return SolveNormalEquations(G, A.transpose() * Y, penalty, options.solver);
    }
    case Solver::kQr: {
      Eigen::MatrixXd Aa, Ya;
      Augment(A, Y, penalty, &Aa, &Ya);
      if (Aa.rows() < Aa.cols())
        throw hsh::Error("Householder QR needs at least as many rows (" + std::to_string(Aa.rows()) +
                         ") as coefficients (" + std::to_string(Aa.cols()) + "): use cod or svd");
      Solution sol;
      sol.coefficients = Eigen::HouseholderQR<Eigen::MatrixXd>(Aa).solve(Ya);
      return sol;
    }
    case Solver::kColPivQr: {
      Eigen::MatrixXd Aa, Ya;
      Augment(A, Y, penalty, &Aa, &Ya);
      Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Aa);
      qr.setThreshold(options.rcond);
      Solution sol;
      sol.coefficients = qr.solve(Ya);
      sol.rank = static_cast<int>(qr.rank());
      return sol;
    }
    case Solver::kCod: {
      Eigen::MatrixXd Aa, Ya;
      Augment(A, Y, penalty, &Aa, &Ya);
      Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
      cod.setThreshold(options.rcond);
      cod.compute(Aa);
      Solution sol;
      sol.coefficients = cod.solve(Ya);
      sol.rank = static_cast<int>(cod.rank());
      return sol;
    }
    case Solver::kSvd: {
      Eigen::MatrixXd Aa, Ya;
      Augment(A, Y, penalty, &Aa, &Ya);
      Eigen::BDCSVD<Eigen::MatrixXd> svd(Aa, Eigen::ComputeThinU | Eigen::ComputeThinV);
      svd.setThreshold(options.rcond);
      Solution sol;
      sol.coefficients = svd.solve(Ya);
      sol.rank = static_cast<int>(svd.rank());
      return sol;
    }
    case Solver::kSparseQr:
      return SolveSparseQr(A, Y, penalty, options);
    case Solver::kTsqr:
      return TsqrSolve(TsqrFactorise(A, Y), A.cols(), penalty);
    case Solver::kCeresDenseQr:
    case Solver::kCeresSparseNormalCholesky:
    case Solver::kCeresCgnr:
      return internal::SolveWithCeres(A, Y, penalty, options);
    case Solver::kLsqr:
      return internal::SolveWithLsqr(A, Y, penalty, options);
    case Solver::kAuto: {
      // Fit() chooses from the conditioning before it holds anything (fit.cpp,
      // ChooseSolver); a caller holding the design gets the rank-revealing cod.
      SolverOptions cod = options;
      cod.solver = Solver::kCod;
      Solution sol = SolveLeastSquares(A, Y, penalty, cod);
      sol.message = "auto: cod on the held design";
      return sol;
    }
  }
  throw hsh::PreconditionError("unknown solver");
}

}  // namespace hshfit
