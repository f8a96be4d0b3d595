#include "hshfit/regularisation.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "internal/enum_names.h"
#include "hsh/error.h"
#include "internal/normal_matrix.h"
#include "internal/symmetric_eigen.h"

namespace hshfit {
namespace {
constexpr internal::EnumName<Regulariser> kRegularisers[] = {{Regulariser::kRidge, "ridge"},
                                                             {Regulariser::kSmoothness, "smoothness"}};
}  // namespace

std::string ToString(Regulariser r) { return internal::EnumToString(kRegularisers, r, "regulariser"); }

Regulariser RegulariserFromString(const std::string& name) {
  return internal::EnumFromString(kRegularisers, name, "regulariser");
}

Eigen::VectorXd PenaltyWeights(const std::vector<hsh::BasisIndex>& index, Regulariser r) {
  Eigen::VectorXd w(static_cast<Eigen::Index>(index.size()));
  for (size_t j = 0; j < index.size(); ++j) {
    const auto& b = index[j];
    w[j] = r == Regulariser::kRidge ? 1.0 : double(b.n) * (b.n + 1) + double(b.p) * (b.p + 1);
  }
  return w;
}

std::vector<double> LogSpace(double lo, double hi, int n) {
  HSH_CHECK(lo > 0 && hi >= lo && n >= 1, "need 0 < lo <= hi and n >= 1");
  std::vector<double> v(n);
  for (int k = 0; k < n; ++k)
    v[k] = n == 1 ? lo : std::exp(std::log(lo) + (std::log(hi) - std::log(lo)) * k / (n - 1));
  return v;
}

RegularisationPath::RegularisationPath(const Eigen::MatrixXd& G, const Eigen::MatrixXd& B,
                                       const Eigen::VectorXd& yy, const Eigen::VectorXd& R,
                                       Eigen::Index n_samples)
    : yy_(yy), n_(n_samples) {
  HSH_CHECK(G.rows() == G.cols() && G.rows() == B.rows() && R.size() == G.rows(), "shape mismatch");
  const double tr = R.sum();
  s_ = tr > 0 ? G.trace() / tr : 1.0;
  if (!(s_ > 0)) s_ = 1.0;
  Eigen::MatrixXd M = G;
  M.diagonal() += s_ * R;
  // Generalised eigenproblem G v = mu M v, M = L L^T, V^T M V = I: with the
  // rank-checked Cholesky factor of M (normal_matrix.h), the symmetric
  // C = L^-1 G L^-T = W diag(mu) W^T and V = L^-T W.
  Eigen::MatrixXd L;
  const internal::RankCheck check = internal::CheckNormalMatrix(M, &L);
  if (!check.full_rank)
    throw hsh::Error("regularisation path: G + s R is numerically singular (" + check.Describe() +
                     "): a function is neither determined by the data nor penalised; use regulariser ridge "
                     "(FitOptions::regulariser), which penalises every function");
  const auto Lt = L.triangularView<Eigen::Lower>();
  Eigen::MatrixXd C = Lt.solve(G);
  C = Lt.solve(C.transpose()).eval();
  C = (0.5 * (C + C.transpose())).eval();
  // LAPACK dsyevd (divide and conquer): several times Eigen's QR iteration
  // at P ~ 10^2..10^3, and model selection runs one per fold and order.
  internal::SymmetricEigen eig = internal::EigenDecompose(C, true);
  V_ = L.transpose().triangularView<Eigen::Upper>().solve(eig.vectors);
  mu_ = eig.values.cwiseMax(0.0).cwiseMin(1.0);
  z_ = V_.transpose() * B;
}

namespace {
// 1 / (mu + t (1 - mu)). Directions that are neither determined by the
// data nor penalised (den below 1e-13, i.e. at the rounding level of the
// generalised eigenproblem) are dropped: a truncated solution instead of
// amplified rounding noise.
inline double Filter(double mu, double t) {
  const double den = mu + t * (1.0 - mu);
  return den > 1e-13 ? 1.0 / den : 0.0;
}
}  // namespace

Eigen::MatrixXd RegularisationPath::Solve(double lambda) const {
  const double t = lambda / s_;
  Eigen::VectorXd d(mu_.size());
  for (Eigen::Index k = 0; k < mu_.size(); ++k) d[k] = Filter(mu_[k], t);
  return V_ * (d.asDiagonal() * z_);
}

double RegularisationPath::EffectiveDof(double lambda) const {
  const double t = lambda / s_;
  double dof = 0;
  for (Eigen::Index k = 0; k < mu_.size(); ++k) dof += mu_[k] * Filter(mu_[k], t);
  return dof;
}

Eigen::VectorXd RegularisationPath::Rss(double lambda) const {
  const double t = lambda / s_;
  Eigen::VectorXd rss = yy_;
  for (Eigen::Index k = 0; k < mu_.size(); ++k) {
    const double d = Filter(mu_[k], t);
    const double coef = -2.0 * d + d * d * mu_[k];
    rss += coef * z_.row(k).cwiseAbs2().transpose();
  }
  return rss.cwiseMax(0.0);
}

double RegularisationPath::Gcv(double lambda) const {
  const double dof = EffectiveDof(lambda);
  const double den = double(n_) - dof;
  if (den <= 0) return std::numeric_limits<double>::infinity();
  return double(n_) * Rss(lambda).sum() / (den * den);
}

double RegularisationPath::MinimiseGcv(std::vector<double> grid) const {
  if (grid.empty()) grid = LogSpace(1e-10 * s_, 1e2 * s_, 49);
  double best = grid.front(), best_v = std::numeric_limits<double>::infinity();
  for (double l : grid) {
    const double v = Gcv(l);
    if (v < best_v) {
      best_v = v;
      best = l;
    }
  }
  return best;
}

}  // namespace hshfit
