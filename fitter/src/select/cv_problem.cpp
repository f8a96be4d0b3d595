#include "internal/cv_problem.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "hshfit/fit.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/regularisation.h"
#include "internal/fold_systems.h"
#include "internal/normal_matrix.h"

namespace hshfit::internal {
namespace {

// Eigenvalues of N below this fraction of the largest are dropped in the
// pseudo-inverse (directions neither determined by the data nor penalised:
// lambda = 0 on gonio data), as in RegularisationPath.
constexpr double kPinvThreshold = 1e-13;
// Cholesky is used when every pivot is above this fraction of the largest
// diagonal entry (well away from the pseudo-inverse's threshold) and the
// rank test of normal_matrix.h passes.
constexpr double kCholeskyPivot = 1e-10;

Eigen::MatrixXd Sub(const Eigen::MatrixXd& M, const std::vector<int>& cols) {
  const Eigen::Index n = static_cast<Eigen::Index>(cols.size());
  Eigen::MatrixXd out(n, n);
  for (Eigen::Index b = 0; b < n; ++b)
    for (Eigen::Index a = 0; a < n; ++a) out(a, b) = M(cols[a], cols[b]);
  return out;
}

Eigen::MatrixXd Rows(const Eigen::MatrixXd& M, const std::vector<int>& cols) {
  Eigen::MatrixXd out(cols.size(), M.cols());
  for (size_t a = 0; a < cols.size(); ++a) out.row(a) = M.row(cols[a]);
  return out;
}

}  // namespace

Eigen::MatrixXd SolvePenalised(const Eigen::MatrixXd& G, const Eigen::VectorXd& penalty, const Eigen::MatrixXd& B,
                               Eigen::MatrixXd* inverse) {
  Eigen::MatrixXd N = G;
  N.diagonal() += penalty;
  NormalSolution s = SolveNormalMatrix(N, B, Factorisation::kLlt, true, inverse != nullptr, kCholeskyPivot,
                                       kPinvThreshold);
  if (inverse) *inverse = std::move(s.inverse);
  return std::move(s.x);
}

std::vector<int> FirstColumns(int n) {
  std::vector<int> c(std::max(n, 0));
  std::iota(c.begin(), c.end(), 0);
  return c;
}

ScoreSetup MakeScoreSetup(const Measurements& data, const std::vector<int>& fold, int n_folds, double max_theta) {
  ScoreSetup s;
  const Eigen::Index S = data.size();
  HSH_CHECK(static_cast<Eigen::Index>(fold.size()) == S, "one fold per sample");
  s.fold = fold;
  s.n_folds = n_folds;
  s.rows.resize(n_folds);
  for (Eigen::Index k = 0; k < S; ++k) s.rows[fold[k]].push_back(k);
  for (int k = 0; k < n_folds; ++k)
    if (s.rows[k].empty()) throw hsh::Error("model selection: cross-validation fold " + std::to_string(k) + " is empty");
  s.f = data.BrdfValues();
  const double floor = 0.01 * s.f.cwiseAbs().mean();
  s.inv_d = s.f.cwiseAbs().cwiseMax(std::max(floor, 1e-300)).cwiseInverse();
  s.fold_scored.assign(n_folds, 0);
  for (Eigen::Index k = 0; k < S; ++k) {
    if (data.x.theta_i[k] > max_theta || data.x.theta_o[k] > max_theta) {
      s.inv_d.row(k).setZero();  // outside the score domain
    } else {
      ++s.n_scored;
      ++s.fold_scored[fold[k]];
    }
  }
  if (s.n_scored == 0) throw hsh::Error("model selection: no sample inside the score domain (theta <= max)");
  return s;
}

CvScore ScoreOf(const ScoreSetup& setup, int n_channels, const std::vector<double>& fold_errors) {
  const int K = setup.n_folds;
  double total = 0;
  for (double e : fold_errors) total += e;
  CvScore r;
  r.score = std::sqrt(total / (double(setup.n_scored) * n_channels));
  std::vector<double> mse(K);
  double mean = 0;
  for (int k = 0; k < K; ++k) {
    mse[k] = fold_errors[k] / (double(std::max<Eigen::Index>(setup.fold_scored[k], 1)) * n_channels);
    mean += mse[k] / K;
  }
  double var = 0;
  for (double v : mse) var += (v - mean) * (v - mean);
  var /= std::max(1, K - 1);
  r.se = std::sqrt(var / K) / (2 * std::max(r.score, 1e-300));
  return r;
}

CvProblem::CvProblem(const Measurements& data, const hsh::Basis& basis, Target target, const ScoreSetup& setup,
                     bool use_sigma)
    : CvProblem(std::move(ForTargets(data, basis, {target}, setup, use_sigma).front())) {}

std::vector<CvProblem> CvProblem::ForTargets(const Measurements& data, const hsh::Basis& basis,
                                             const std::vector<Target>& targets, const ScoreSetup& setup,
                                             bool use_sigma) {
  auto designs = std::make_shared<const std::vector<Eigen::MatrixXd>>(FoldDesigns(basis, data.x, setup.rows));
  std::shared_ptr<const FoldGrams> unweighted;
  std::vector<CvProblem> out;
  out.reserve(targets.size());
  for (Target t : targets) {
    std::shared_ptr<const FoldGrams> grams;
    if (TargetRowWeights(data, t, use_sigma).size() == 0) {
      if (!unweighted) unweighted = std::make_shared<const FoldGrams>(MakeFoldGrams(*designs, {}, setup.rows));
      grams = unweighted;
    }
    out.push_back(CvProblem(data, basis, t, setup, use_sigma, designs, std::move(grams)));
  }
  return out;
}

CvProblem::CvProblem(const Measurements& data, const hsh::Basis& basis, Target target, const ScoreSetup& setup,
                     bool use_sigma, std::shared_ptr<const std::vector<Eigen::MatrixXd>> designs,
                     std::shared_ptr<const FoldGrams> grams)
    : setup_(&setup), target_(target), A_(std::move(designs)), grams_(std::move(grams)), S_(data.size()) {
  cc_ = TargetFactor(data.x, target);
  const Eigen::VectorXd w = TargetRowWeights(data, target, use_sigma);
  weighted_ = w.size() > 0;
  R_ = PenaltyWeights(basis.index(), Regulariser::kSmoothness);
  index_ = basis.index();
  if (!grams_) grams_ = std::make_shared<const FoldGrams>(MakeFoldGrams(*A_, w, setup.rows));
  rhs_ = MakeFoldRhs(*A_, TargetValues(data, target), w, setup.rows);
}

double CvProblem::LambdaScale(int n) const {
  const double r = R_.head(n).sum();
  return r > 0 ? G().topLeftCorner(n, n).trace() / (double(S_) * r) : 1.0;
}

double CvProblem::ToBrdf(double v, Eigen::Index s) const {
  return v / cc_[s];
}

Eigen::MatrixXd CvProblem::HeldOutPrediction(int k, const std::vector<int>& cols, const Eigen::MatrixXd& c) const {
  const Eigen::MatrixXd& A = (*A_)[k];
  bool prefix = true;
  for (size_t j = 0; j < cols.size() && prefix; ++j) prefix = cols[j] == static_cast<int>(j);
  if (prefix) return A.leftCols(cols.size()) * c;
  // The coefficients scattered into every column (zeros elsewhere): no copy
  // of the fold's rows, whose fresh pages cost more than the extra flops.
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(A.cols(), c.cols());
  for (size_t j = 0; j < cols.size(); ++j) full.row(cols[j]) = c.row(j);
  return A * full;
}

double CvProblem::HeldOutError(int k, const Eigen::MatrixXd& pred) const {
  const auto& rows = setup_->rows[k];
  double e = 0;
  for (size_t r = 0; r < rows.size(); ++r) {
    const Eigen::Index s = rows[r];
    for (Eigen::Index ch = 0; ch < pred.cols(); ++ch) {
      const double d = (ToBrdf(pred(r, ch), s) - setup_->f(s, ch)) * setup_->inv_d(s, ch);
      e += d * d;
    }
  }
  return e;
}

std::vector<std::vector<double>> CvProblem::PrefixFoldErrors(int n, const std::vector<double>& lambdas) const {
  return std::move(PrefixFoldErrors({this}, n, lambdas).front());
}

std::vector<std::vector<std::vector<double>>> CvProblem::PrefixFoldErrors(
    const std::vector<const CvProblem*>& problems, int n, const std::vector<double>& lambdas) {
  const size_t T = problems.size();
  std::vector<std::vector<std::vector<double>>> err(T);
  // Groups of problems that share one path per fold, in the problems' order.
  std::vector<std::vector<size_t>> groups;
  for (size_t t = 0; t < T; ++t) {
    auto g = std::find_if(groups.begin(), groups.end(),
                          [&](const std::vector<size_t>& x) { return problems[x.front()]->SharesGramsWith(*problems[t]); });
    if (g == groups.end()) groups.push_back({t});
    else g->push_back(t);
  }
  for (const std::vector<size_t>& group : groups) {
    const CvProblem& p0 = *problems[group.front()];
    const int K = p0.setup_->n_folds;
    const Eigen::VectorXd R = p0.R_.head(n);
    const Eigen::Index C = p0.rhs_.B_total.cols(), L = static_cast<Eigen::Index>(lambdas.size());
    const Eigen::Index Tg = static_cast<Eigen::Index>(group.size());
    for (size_t t : group) err[t].assign(lambdas.size(), std::vector<double>(K, 0.0));
    // Right-hand sides of the group side by side (problem j: columns j C ..),
    // the coefficients of every problem and lambda side by side (problem j,
    // lambda l: columns (j L + l) C ..).
    Eigen::MatrixXd B(n, Tg * C), coef(n, Tg * L * C);
    Eigen::VectorXd yy(Tg * C);
    for (int k = 0; k < K; ++k) {
      const Eigen::Index n_train = p0.S_ - static_cast<Eigen::Index>(p0.setup_->rows[k].size());
      for (Eigen::Index j = 0; j < Tg; ++j) {
        const CvProblem& p = *problems[group[static_cast<size_t>(j)]];
        B.middleCols(j * C, C) = p.rhs_.B_total.topRows(n) - p.rhs_.B[k].topRows(n);
        yy.segment(j * C, C) = p.rhs_.yy_total - p.rhs_.yy[k];
      }
      const RegularisationPath path(p0.G().topLeftCorner(n, n) - p0.grams_->G[k].topLeftCorner(n, n), B, yy, R,
                                    n_train);
      for (Eigen::Index l = 0; l < L; ++l) {
        const Eigen::MatrixXd c = path.Solve(lambdas[l] * double(n_train));
        for (Eigen::Index j = 0; j < Tg; ++j) coef.middleCols((j * L + l) * C, C) = c.middleCols(j * C, C);
      }
      const Eigen::MatrixXd pred = (*p0.A_)[k].leftCols(n) * coef;  // every problem and lambda at once
      for (Eigen::Index j = 0; j < Tg; ++j) {
        const size_t t = group[static_cast<size_t>(j)];
        for (Eigen::Index l = 0; l < L; ++l)
          err[t][l][k] = problems[t]->HeldOutError(k, pred.middleCols((j * L + l) * C, C));
      }
    }
  }
  return err;
}

std::vector<double> CvProblem::FoldErrors(const std::vector<int>& cols, double lambda,
                                          const FoldCoefficientAdjust& adjust) const {
  const int K = setup_->n_folds;
  std::vector<double> err(K);
  Eigen::VectorXd R(cols.size());
  for (size_t j = 0; j < cols.size(); ++j) R[j] = R_[cols[j]];
  const Eigen::MatrixXd Gs = Sub(G(), cols), Bs = Rows(rhs_.B_total, cols);
  for (int k = 0; k < K; ++k) {
    const Eigen::Index n_train = S_ - static_cast<Eigen::Index>(setup_->rows[k].size());
    const Eigen::MatrixXd Gt = Gs - Sub(grams_->G[k], cols);
    const Eigen::VectorXd penalty = (lambda * double(n_train)) * R;
    Eigen::MatrixXd c = SolvePenalised(Gt, penalty, Bs - Rows(rhs_.B[k], cols));
    if (adjust) adjust(k, Gt, penalty, &c);
    err[k] = HeldOutError(k, HeldOutPrediction(k, cols, c));
  }
  return err;
}

Eigen::MatrixXd CvProblem::HeldOutBrdf(const std::vector<int>& cols, double lambda) const {
  Eigen::MatrixXd out(S_, rhs_.B_total.cols());
  Eigen::VectorXd R(cols.size());
  for (size_t j = 0; j < cols.size(); ++j) R[j] = R_[cols[j]];
  const Eigen::MatrixXd Gs = Sub(G(), cols), Bs = Rows(rhs_.B_total, cols);
  for (int k = 0; k < setup_->n_folds; ++k) {
    const auto& rows = setup_->rows[k];
    const Eigen::Index n_train = S_ - static_cast<Eigen::Index>(rows.size());
    const Eigen::MatrixXd c =
        SolvePenalised(Gs - Sub(grams_->G[k], cols), (lambda * double(n_train)) * R, Bs - Rows(rhs_.B[k], cols));
    const Eigen::MatrixXd pred = HeldOutPrediction(k, cols, c);
    for (size_t r = 0; r < rows.size(); ++r)
      for (Eigen::Index ch = 0; ch < pred.cols(); ++ch) out(rows[r], ch) = ToBrdf(pred(r, ch), rows[r]);
  }
  return out;
}

Eigen::MatrixXd CvProblem::Gram(const std::vector<int>& cols) const { return Sub(G(), cols); }

Eigen::MatrixXd CvProblem::Rhs(const std::vector<int>& cols) const { return Rows(rhs_.B_total, cols); }

std::vector<int> CvProblem::ColumnsOf(const std::vector<hsh::BasisIndex>& keep) const {
  std::vector<int> cols;
  for (const auto& b : keep) {
    const auto it = std::find(index_.begin(), index_.end(), b);
    if (it == index_.end())
      throw hsh::Error("function (" + std::to_string(b.n) + ", " + std::to_string(b.m) + ", " + std::to_string(b.p) +
                       ", " + std::to_string(b.q) + ") is not in the basis");
    cols.push_back(static_cast<int>(it - index_.begin()));
  }
  return cols;
}

Eigen::MatrixXd CvProblem::FitAll(const std::vector<int>& cols, double lambda, Eigen::MatrixXd* se) const {
  const Eigen::MatrixXd G = Sub(this->G(), cols), B = Rows(rhs_.B_total, cols);
  Eigen::VectorXd pen(cols.size());
  for (size_t j = 0; j < cols.size(); ++j) pen[j] = lambda * double(S_) * R_[cols[j]];
  Eigen::MatrixXd Ninv;
  const Eigen::MatrixXd c = SolvePenalised(G, pen, B, se ? &Ninv : nullptr);
  if (se) {
    const Eigen::VectorXd v = (Ninv * G * Ninv).diagonal().cwiseMax(0.0);
    const double dfree = std::max<double>(1.0, double(S_) - double(cols.size()));
    se->resize(c.rows(), c.cols());
    for (Eigen::Index ch = 0; ch < c.cols(); ++ch) {
      // RSS = yy - 2 c^T B + c^T G c (weighted).
      const Eigen::VectorXd cc = c.col(ch);
      const double rss = std::max(0.0, rhs_.yy_total[ch] - 2 * cc.dot(B.col(ch)) + cc.dot(G * cc));
      se->col(ch) = (v * (rss / dfree)).cwiseSqrt();
    }
  }
  return c;
}

}  // namespace hshfit::internal
