#include "internal/least_distance.h"

#include <Eigen/Householder>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "hsh/error.h"

namespace hshfit::internal {

namespace {

// The QR factorisation M_P = Q [R; 0] of the passive columns, kept up to
// date as columns join (one Householder reflection) and leave (Givens
// rotations restore the triangle), with Q^T e: each least-squares
// subproblem then costs a back substitution instead of a new QR
// (Lawson & Hanson, ch. 24, the updating their NNLS code does).
class PassiveQr {
 public:
  PassiveQr(Eigen::Index rows, const Eigen::VectorXd& e)
      : Q_(Eigen::MatrixXd::Identity(rows, rows)), R_(rows, std::min<Eigen::Index>(rows, 64)), qe_(e) {}
  Eigen::Index size() const { return k_; }
  Eigen::Index capacity() const { return Q_.rows(); }
  void Add(const Eigen::VectorXd& column) {
    HSH_CHECK(k_ < Q_.rows(), "nnls: more passive columns than rows");
    if (k_ == R_.cols()) R_.conservativeResize(Eigen::NoChange, std::min<Eigen::Index>(Q_.rows(), 2 * R_.cols()));
    Eigen::VectorXd w = Q_.transpose() * column;
    const Eigen::Index m = Q_.rows() - k_;
    Eigen::VectorXd v = w.tail(m);
    const double alpha = v.norm();
    if (alpha > 0) {
      const double beta = v[0] >= 0 ? -alpha : alpha;  // w_k becomes beta
      v[0] -= beta;
      const double vv = v.squaredNorm();
      if (vv > 0) {
        // H = I - 2 v v^T / v^T v on rows k.. : Q <- Q H, qe <- H qe.
        const Eigen::VectorXd Qv = Q_.rightCols(m) * v;
        Q_.rightCols(m).noalias() -= (2.0 / vv) * Qv * v.transpose();
        qe_.tail(m) -= (2.0 * v.dot(qe_.tail(m)) / vv) * v;
      }
      w[k_] = beta;
    }
    R_.col(k_).head(k_ + 1) = w.head(k_ + 1);
    ++k_;
  }
  // Replaces the factor by the QR of `columns` (the first passive ones), by
  // one blocked Householder QR: a warm start's many columns at the cost of
  // a few updates each.
  void Reset(const Eigen::MatrixXd& columns, const Eigen::VectorXd& e) {
    const Eigen::Index k = columns.cols();
    HSH_CHECK(k <= Q_.rows(), "nnls: more passive columns than rows");
    if (k == 0) {
      Q_.setIdentity();
      qe_ = e;
      k_ = 0;
      return;
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(columns);
    Q_ = qr.householderQ();
    if (R_.cols() < k) R_.resize(Eigen::NoChange, k);
    R_.leftCols(k).setZero();
    R_.topLeftCorner(k, k) = qr.matrixQR().topRows(k).triangularView<Eigen::Upper>();
    qe_ = Q_.transpose() * e;
    k_ = k;
  }
  // Drops passive column i (0-based position).
  void Remove(Eigen::Index i) {
    for (Eigen::Index c = i; c + 1 < k_; ++c) R_.col(c).head(c + 2) = R_.col(c + 1).head(c + 2);
    --k_;
    for (Eigen::Index l = i; l < k_; ++l) {
      // Zero R(l + 1, l) by a rotation of rows l, l + 1.
      const double a = R_(l, l), b = R_(l + 1, l);
      const double r = std::hypot(a, b);
      if (r == 0) continue;
      const double c = a / r, s = b / r;
      for (Eigen::Index j = l; j < k_; ++j) {
        const double x = R_(l, j), y = R_(l + 1, j);
        R_(l, j) = c * x + s * y;
        R_(l + 1, j) = -s * x + c * y;
      }
      R_(l + 1, l) = 0;
      const double x = qe_[l], y = qe_[l + 1];
      qe_[l] = c * x + s * y;
      qe_[l + 1] = -s * x + c * y;
      const Eigen::VectorXd ql = Q_.col(l), ql1 = Q_.col(l + 1);
      Q_.col(l) = c * ql + s * ql1;
      Q_.col(l + 1) = -s * ql + c * ql1;
    }
  }
  // The least-squares solution on the passive columns.
  Eigen::VectorXd Solve() const {
    return R_.topLeftCorner(k_, k_).triangularView<Eigen::Upper>().solve(qe_.head(k_));
  }
  // |R_jj| relative to the largest: the conditioning of the passive set.
  double SmallestPivotRatio() const {
    if (k_ == 0) return 1;
    const Eigen::VectorXd d = R_.topLeftCorner(k_, k_).diagonal().cwiseAbs();
    return d.minCoeff() / d.maxCoeff();
  }

 private:
  Eigen::MatrixXd Q_, R_;
  Eigen::VectorXd qe_;
  Eigen::Index k_ = 0;
};

}  // namespace

NnlsResult Nnls(const Eigen::MatrixXd& M, const Eigen::VectorXd& e, int max_iterations,
               const std::vector<Eigen::Index>& start) {
  HSH_CHECK(M.rows() == e.size(), "nnls: M and e differ in rows");
  const Eigen::Index n = M.cols();
  if (max_iterations < 0) max_iterations = static_cast<int>(3 * n + 30);
  NnlsResult r;
  r.u = Eigen::VectorXd::Zero(n);
  std::vector<char> passive(n, 0);
  // Variables refused since u last changed: entering, their subproblem
  // value was not positive, or their column was (numerically) dependent on
  // the passive ones (possible only by rounding: in exact arithmetic a
  // variable with w_j > 0 enters positive and independent, L&H Lemma 23.17).
  std::vector<char> refused(n, 0);
  // Dual feasibility tolerance: the rounding of M^T (e - M u) is about
  // eps (rows of M) |M| |e - M u|; ten times that, with |M| the largest
  // column norm, as in Lawson & Hanson's own code.
  const double mnorm = n ? M.colwise().norm().maxCoeff() : 0.0;
  const double eps = std::numeric_limits<double>::epsilon();
  auto tolerance = [&](double res) {
    return 10.0 * eps * double(std::max<Eigen::Index>(M.rows(), n)) * mnorm * std::max(res, 1.0);
  };
  PassiveQr qr(M.rows(), e);
  std::vector<Eigen::Index> p_cols;  // passive variables, in the factor's column order
  Eigen::VectorXd residual = e;
  if (!start.empty()) {
    // Warm start: the passive subproblem on `start` (columns dependent on
    // those before them to rounding refused, as when entering), then the
    // variables it makes non-positive leave, all at once, until the rest
    // is positive.
    std::vector<Eigen::Index> first;
    for (const Eigen::Index j : start) {
      HSH_CHECK(j >= 0 && j < n, "nnls: a warm-start variable is out of range");
      if (!passive[j] && static_cast<Eigen::Index>(first.size()) < qr.capacity()) {
        passive[j] = 1;
        first.push_back(j);
      }
    }
    // One blocked QR of them all; if that finds a column dependent on
    // the others (to rounding), they join one at a time instead, each
    // refused as when entering.
    qr.Reset(M(Eigen::all, first), e);
    if (qr.SmallestPivotRatio() >= 1e3 * eps) {
      p_cols = first;
    } else {
      qr.Reset(Eigen::MatrixXd(M.rows(), 0), e);
      for (const Eigen::Index j : first) {
        qr.Add(M.col(j));
        if (qr.SmallestPivotRatio() < 1e3 * eps) {
          qr.Remove(qr.size() - 1);
          passive[j] = 0;
          continue;
        }
        p_cols.push_back(j);
      }
    }
    while (!p_cols.empty()) {
      ++r.iterations;
      const Eigen::VectorXd s = qr.Solve();
      bool all_positive = true;
      for (size_t k = p_cols.size(); k-- > 0;)
        if (!(s[static_cast<Eigen::Index>(k)] > 0)) {
          all_positive = false;
          passive[p_cols[k]] = 0;
          qr.Remove(static_cast<Eigen::Index>(k));
          p_cols.erase(p_cols.begin() + static_cast<std::ptrdiff_t>(k));
        }
      if (all_positive) {
        for (size_t k = 0; k < p_cols.size(); ++k) r.u[p_cols[k]] = s[static_cast<Eigen::Index>(k)];
        break;
      }
    }
    residual = e - M(Eigen::all, p_cols) * r.u(p_cols);
  }
  Eigen::VectorXd w = M.transpose() * residual;
  while (true) {
    // Most positive dual among the active variables.
    Eigen::Index t = -1;
    double best = tolerance(residual.norm());
    for (Eigen::Index j = 0; j < n; ++j)
      if (!passive[j] && !refused[j] && w[j] > best) {
        best = w[j];
        t = j;
      }
    if (t < 0 || qr.size() == qr.capacity()) break;
    passive[t] = 1;
    p_cols.push_back(t);
    qr.Add(M.col(t));
    bool entering = true;
    // Inner loop: least squares on the passive columns, cut back to feasibility.
    while (true) {
      if (r.iterations >= max_iterations) {
        r.converged = false;
        return r;
      }
      ++r.iterations;
      const Eigen::VectorXd s = qr.Solve();
      if (entering) {
        entering = false;
        // A column dependent on the passive ones to rounding (pivot below
        // ~1e3 eps of the largest) or entering non-positive is refused.
        if (!(s[s.size() - 1] > 0) || qr.SmallestPivotRatio() < 1e3 * eps) {
          passive[t] = 0;
          refused[t] = 1;
          p_cols.pop_back();
          qr.Remove(qr.size() - 1);
          break;
        }
      }
      bool all_positive = true;
      for (Eigen::Index k = 0; k < s.size(); ++k)
        if (!(s[k] > 0)) all_positive = false;
      if (all_positive) {
        for (size_t k = 0; k < p_cols.size(); ++k) r.u[p_cols[k]] = s[static_cast<Eigen::Index>(k)];
        break;
      }
      // Largest step from u towards s that keeps u >= 0; the variable that
      // limits it (and any other that reaches 0) leaves the passive set.
      double alpha = 1.0;
      size_t limit = p_cols.size();
      for (size_t k = 0; k < p_cols.size(); ++k) {
        const double sk = s[static_cast<Eigen::Index>(k)], uk = r.u[p_cols[k]];
        if (!(sk > 0) && uk / (uk - sk) < alpha) {
          alpha = uk / (uk - sk);
          limit = k;
        }
      }
      for (size_t k = 0; k < p_cols.size(); ++k) {
        double& uk = r.u[p_cols[k]];
        uk += alpha * (s[static_cast<Eigen::Index>(k)] - uk);
      }
      for (size_t k = p_cols.size(); k-- > 0;) {
        double& uk = r.u[p_cols[k]];
        if (k == limit || uk <= 0) {
          uk = 0;
          passive[p_cols[k]] = 0;
          qr.Remove(static_cast<Eigen::Index>(k));
          p_cols.erase(p_cols.begin() + static_cast<std::ptrdiff_t>(k));
        }
      }
      if (p_cols.empty()) break;
    }
    if (refused[t]) continue;
    std::fill(refused.begin(), refused.end(), 0);
    residual = e - M(Eigen::all, p_cols) * r.u(p_cols);  // u vanishes off the passive set
    w = M.transpose() * residual;
  }
  return r;
}

LeastDistanceResult LeastDistance(const Eigen::MatrixXd& E, const Eigen::VectorXd& f,
                                  const std::vector<Eigen::Index>& start) {
  HSH_CHECK(E.rows() == f.size(), "least distance: E and f differ in rows");
  const Eigen::Index m = E.rows(), n = E.cols();
  LeastDistanceResult out;
  out.z = Eigen::VectorXd::Zero(n);
  out.multipliers = Eigen::VectorXd::Zero(m);
  if (m == 0 || (f.array() <= 0).all()) return out;  // z = 0 is feasible, and the least
  Eigen::MatrixXd M(n + 1, m);
  M.topRows(n) = E.transpose();
  M.row(n) = f.transpose();
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n + 1);
  e[n] = 1.0;
  const NnlsResult nn = Nnls(M, e, -1, start);
  out.converged = nn.converged;
  const Eigen::VectorXd r = M * nn.u - e;
  // ||r|| = 0 (to rounding: r_{n+1} = -1 + f^T u, so 1 + r_{n+1} = f^T u
  // carries the whole solution) means no z satisfies E z >= f.
  if (!(std::abs(r[n]) > 1e3 * std::numeric_limits<double>::epsilon())) {
    out.feasible = false;
    return out;
  }
  out.z = -r.head(n) / r[n];
  out.multipliers = nn.u / (-r[n]);
  return out;
}

}  // namespace hshfit::internal
