// Tikhonov regularisation and the choice of its weight lambda.
//
// The penalty is lambda * sum_j R_j c_j^2 with R diagonal:
//   ridge:       R_j = 1
//   smoothness:  R_j = n(n+1) + p(p+1)   for function (n, m, p, q)
// (the eigenvalues of the Laplacian on each factor for HSH: high orders pay
// more, the constant pays nothing; for Zernike the same radial weights).
//
// RegularisationPath diagonalises the normal equations once for all lambda:
// with the generalised eigenproblem G v = mu (G + s R) v, V^T (G + s R) V = I,
// (G + lambda R)^-1 = V diag(1 / (mu + (lambda/s)(1 - mu))) V^T, so the
// solution, residual, effective degrees of freedom trace(H) and GCV cost O(P C)
// per lambda after one O(P^3) decomposition (s balances the two matrices).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hsh/basis.h"

namespace hshfit {

enum class Regulariser { kRidge, kSmoothness };
std::string ToString(Regulariser r);                        // "ridge" | "smoothness"
Regulariser RegulariserFromString(const std::string& name);  // throws hsh::Error

// Diagonal R for the functions `index`.
Eigen::VectorXd PenaltyWeights(const std::vector<hsh::BasisIndex>& index, Regulariser r);

// n log-spaced values from lo to hi (inclusive).
std::vector<double> LogSpace(double lo, double hi, int n);

class RegularisationPath {
 public:
  // G = A^T W A, B = A^T W Y, yy = diag(Y^T W Y), R the penalty weights.
  RegularisationPath(const Eigen::MatrixXd& G, const Eigen::MatrixXd& B, const Eigen::VectorXd& yy,
                     const Eigen::VectorXd& R, Eigen::Index n_samples);

  Eigen::MatrixXd Solve(double lambda) const;  // P x C coefficients
  double EffectiveDof(double lambda) const;     // trace of the hat matrix
  Eigen::VectorXd Rss(double lambda) const;     // weighted residual sum of squares per channel
  // Generalised cross-validation, summed over channels:
  // GCV = S * RSS / (S - trace H)^2.
  double Gcv(double lambda) const;
  // Lambda of the GCV minimum on a grid (default: 10^-10 .. 10^2 relative to
  // trace(G)/trace(R), 49 points).
  double MinimiseGcv(std::vector<double> grid = {}) const;
  // A lambda scale for this problem: trace(G) / trace(R).
  double scale() const { return s_; }

 private:
  Eigen::MatrixXd V_;  // generalised eigenvectors
  Eigen::VectorXd mu_;
  Eigen::MatrixXd z_;  // V^T B
  Eigen::VectorXd yy_;
  double s_ = 1.0;
  Eigen::Index n_ = 0;
};

}  // namespace hshfit
