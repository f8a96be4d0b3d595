// Private: the cross-validation problem of model selection for one basis and
// fitted quantity (model_selection.h states the score), shared by the order
// scan, the coefficient pruning and the stability checks.
//
// Holds the design rows A_k of each fold (unweighted, fold_systems.h), the
// per-fold weighted normal equations G_k = A_k^T W_k^2 A_k,
// B_k = A_k^T W_k^2 Y_k (W = diag(1/sigma) in target units when weighted)
// and their totals. The fit of fold k uses the other folds:
//   c_k = argmin (1/n_k) ||Y_-k - A_-k c||^2 + lambda sum_j R_j c_j^2
// (n_k training samples, R the smoothness weights), and its held-out error
//   e_k = sum_{s in fold k, scored} sum_ch ((f_hat_s - f_s) / d_s)^2
// in BRDF units. score = sqrt(sum_k e_k / (n_scored C)); its standard error
// from the spread of the per-fold means m_k = e_k / (n_scored_k C):
// se(score) = sd(m) / sqrt(K) / (2 score) (delta method for the square root).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "hshfit/cross_validation.h"

#include "hsh/basis.h"
#include "hshfit/measurements.h"
#include "hshfit/model.h"
#include "internal/fold_systems.h"

namespace hshfit::internal {

// The folds and the score domain, common to every candidate.
struct ScoreSetup {
  std::vector<int> fold;                        // fold of each sample
  int n_folds = 0;
  std::vector<std::vector<Eigen::Index>> rows;  // samples of each fold
  Eigen::MatrixXd f;                            // BRDF values, S x C
  Eigen::MatrixXd inv_d;                        // 1 / d_s; 0 outside the score domain
  Eigen::Index n_scored = 0;                    // samples inside the score domain
  std::vector<Eigen::Index> fold_scored;        // per fold
};

// d_s = max(|f_s|, 0.01 mean |f|); samples with theta_i or theta_o above
// max_theta are not scored. Throws hsh::Error when no sample is scored.
ScoreSetup MakeScoreSetup(const Measurements& data, const std::vector<int>& fold, int n_folds, double max_theta);

struct CvScore {
  double score = 0, se = 0;
};

// Score of per-fold error sums e_k (header comment).
CvScore ScoreOf(const ScoreSetup& setup, int n_channels, const std::vector<double>& fold_errors);

class CvProblem {
 public:
  // `setup` must outlive the problem.
  CvProblem(const Measurements& data, const hsh::Basis& basis, Target target, const ScoreSetup& setup,
            bool use_sigma);
  // The problems of several fitted quantities of one basis (one per target,
  // in order): the basis is evaluated at the samples once and the fold
  // designs are shared, and so are the Grams when no target has row weights
  // (then every target's G is the same).
  static std::vector<CvProblem> ForTargets(const Measurements& data, const hsh::Basis& basis,
                                           const std::vector<Target>& targets, const ScoreSetup& setup,
                                           bool use_sigma);

  int size() const { return static_cast<int>(R_.size()); }
  const Eigen::VectorXd& penalty_weights() const { return R_; }
  // trace(G_n) / (S trace(R_n)) over the first n columns (1 when R_n = 0):
  // the lambda scale of the order scan's relative grid.
  double LambdaScale(int n) const;

  // Per-fold errors e_k of the fits of the first n columns at each lambda
  // (one generalised eigendecomposition per fold for the whole sweep,
  // RegularisationPath, and one product of the held-out rows with every
  // lambda's coefficients): result[l][k].
  std::vector<std::vector<double>> PrefixFoldErrors(int n, const std::vector<double>& lambdas) const;
  // PrefixFoldErrors of several problems at once (result[t][l][k] for
  // problems[t]). Problems of one basis whose Grams are shared
  // (SharesGramsWith: ForTargets without row weights) share each fold's
  // regularisation path: its generalised eigendecomposition depends on G_k
  // and R only, so the targets' right-hand sides ride on one factorisation
  // (the order scan's bulk at S ~ 1e4); the others get paths of their own.
  // The same errors as problem by problem, to rounding.
  static std::vector<std::vector<std::vector<double>>> PrefixFoldErrors(const std::vector<const CvProblem*>& problems,
                                                                        int n, const std::vector<double>& lambdas);
  // Whether this problem and `other` have the same folds and Grams.
  bool SharesGramsWith(const CvProblem& other) const { return grams_ == other.grams_ && A_ == other.A_; }
  // Per-fold errors of the fits of the columns `cols` (indices into the
  // basis) at one lambda.
  // `adjust`, when given, replaces each fold's coefficients (e.g. by the
  // plausible fit's constrained ones; cross_validation.h); here the folds
  // run one after another, in order, on the calling thread.
  std::vector<double> FoldErrors(const std::vector<int>& cols, double lambda,
                                 const FoldCoefficientAdjust& adjust = {}) const;
  // The fit of the columns `cols` on all samples (|cols| x C coefficients)
  // and, when `se` is not null, sqrt of the diagonal of the unscaled
  // covariance N^-1 G N^-1 (N = G + lambda S R) times the residual
  // variance RSS / (S - |cols|) of each channel (|cols| x C).
  Eigen::MatrixXd FitAll(const std::vector<int>& cols, double lambda, Eigen::MatrixXd* se = nullptr) const;
  // BRDF values of every sample predicted by the fit of `cols` without its
  // fold (S x C).
  Eigen::MatrixXd HeldOutBrdf(const std::vector<int>& cols, double lambda) const;

  // The weighted normal equations of the columns `cols` over all samples.
  Eigen::MatrixXd Gram(const std::vector<int>& cols) const;
  Eigen::MatrixXd Rhs(const std::vector<int>& cols) const;
  const Eigen::VectorXd& yy() const { return rhs_.yy_total; }
  bool weighted() const { return weighted_; }
  const std::vector<hsh::BasisIndex>& index() const { return index_; }
  // Column of each function of `keep` (throws hsh::Error for one not in the basis).
  std::vector<int> ColumnsOf(const std::vector<hsh::BasisIndex>& keep) const;

 private:
  CvProblem(const Measurements& data, const hsh::Basis& basis, Target target, const ScoreSetup& setup,
            bool use_sigma, std::shared_ptr<const std::vector<Eigen::MatrixXd>> designs,
            std::shared_ptr<const FoldGrams> grams);
  const Eigen::MatrixXd& G() const { return grams_->total; }
  // A prediction of sample s in target units, in BRDF units.
  double ToBrdf(double v, Eigen::Index s) const;
  // e_k of the held-out predictions `pred` (fold k's rows x C, target units).
  double HeldOutError(int k, const Eigen::MatrixXd& pred) const;
  // Fold k's rows of the design of the columns `cols` times c (|cols| x C).
  Eigen::MatrixXd HeldOutPrediction(int k, const std::vector<int>& cols, const Eigen::MatrixXd& c) const;

  const ScoreSetup* setup_;
  Target target_;
  bool weighted_ = false;
  Eigen::VectorXd cc_;  // the target factor k (TargetFactor), y = k f
  Eigen::VectorXd R_;   // smoothness weights of every column
  std::vector<hsh::BasisIndex> index_;
  std::shared_ptr<const std::vector<Eigen::MatrixXd>> A_;  // unweighted design rows of each fold
  std::shared_ptr<const FoldGrams> grams_;                 // G_k (weighted) and G
  FoldRhs rhs_;                                            // B_k, yy_k (weighted) and totals
  Eigen::Index S_ = 0;
};

// Columns 0 .. n-1.
std::vector<int> FirstColumns(int n);

// (G + diag(penalty))^-1 B for symmetric positive semi-definite G: Cholesky
// when its pivots are healthy, else a truncated eigen pseudo-inverse (eigenvalues below 1e-13 of the largest
// dropped, as RegularisationPath does). When `inverse` is not null it
// receives the (pseudo-)inverse itself.
Eigen::MatrixXd SolvePenalised(const Eigen::MatrixXd& G, const Eigen::VectorXd& penalty, const Eigen::MatrixXd& B,
                               Eigen::MatrixXd* inverse = nullptr);

}  // namespace hshfit::internal
