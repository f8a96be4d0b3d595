// K-fold cross-validation of regularised least-squares fits, computed from
// per-fold normal equations (no S x P matrix is held): the training normal
// equations of fold f are the totals minus fold f's, and the held-out
// residual ||y_f - A_f c||^2 = y_f^T y_f - 2 c^T B_f + c^T G_f c.
//
// Folds are random (seeded) or grouped by incidence direction: for
// gonioreflectometer data, random folds leave neighbours of every held-out
// sample in the training set and hide extrapolation failure between the
// measured incidences; grouped folds measure it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <functional>
#include <vector>

#include "hsh/basis.h"
#include "hshfit/regularisation.h"

namespace hshfit {

enum class FoldKind { kRandom, kIncidence };
std::string ToString(FoldKind k);                    // "random" | "incidence"
FoldKind FoldKindFromString(const std::string& name);

// Incidence groups: samples with the same u_i (theta_i only when
// `isotropic`), within `tolerance` radians. Returns the group of each sample
// and sets *n_groups.
std::vector<int> IncidenceGroups(const hsh::DirectionPairs& x, bool isotropic, int* n_groups,
                                 double tolerance = 1e-3);

// Fold of each sample. kIncidence with n_groups <= k gives leave-one-
// incidence-out; otherwise groups are dealt to k folds at random.
std::vector<int> MakeFolds(const hsh::DirectionPairs& x, FoldKind kind, int k, bool isotropic,
                           std::uint64_t seed, int* n_folds);

struct CvCurve {
  std::vector<double> lambda;
  std::vector<double> mse;      // mean held-out weighted squared error per sample (summed over channels)
  std::vector<double> mse_se;   // standard error of mse across folds
  int n_folds = 0;
  int best = 0;                 // index of the minimum
  int one_se = 0;               // largest lambda within one standard error of the minimum
};

// Cross-validated error of the fit of `basis` (its first `n_columns`
// functions; 0 = all) at every lambda of `lambdas`.
CvCurve CrossValidate(const hsh::Basis& basis, const hsh::DirectionPairs& x, const Eigen::MatrixXd& Y,
                      const Eigen::VectorXd& row_weight, const std::vector<int>& fold, int n_folds,
                      const Eigen::VectorXd& R, const std::vector<double>& lambdas);

// Held-out predictions at one lambda: sample s predicted by the fit on all
// folds but its own (target units, unweighted). S x C. `adjust`, when
// given, replaces fold k's coefficients c (one column per channel) from
// that fold's training Gram G and penalty diag(lambda R): e.g. by the
// constrained solution of a plausible fit (plausible_fit.h). With `adjust`
// the folds run on WorkerThreads() threads at once (the adjustment is what
// costs), so it is called from several threads, one fold each; a result
// that depends on k alone keeps the predictions independent of the thread
// count.
using FoldCoefficientAdjust =
    std::function<void(int k, const Eigen::MatrixXd& G, const Eigen::VectorXd& penalty, Eigen::MatrixXd* c)>;
Eigen::MatrixXd CrossValidatedPredictions(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                          const Eigen::MatrixXd& Y, const Eigen::VectorXd& row_weight,
                                          const std::vector<int>& fold, int n_folds, const Eigen::VectorXd& R,
                                          double lambda, const FoldCoefficientAdjust& adjust = {});

}  // namespace hshfit
