// A fitted reciprocal BRDF model: a basis (family, order), one coefficient
// column per channel, and the provenance and statistics of the fit
// (CONVENTIONS.md section 6, model file).
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hsh/basis.h"

namespace hshfit {

// The quantity the coefficients represent (CONVENTIONS 3, "Fitted quantity"):
// f itself, or f cos theta_i cos theta_o. Evaluation always returns f.
enum class Target { kBrdf, kBrdfCosCos };
std::string ToString(Target t);                     // "brdf" | "brdf-coscos"
Target TargetFromString(const std::string& name);   // throws hsh::Error

struct Model {
  hsh::Family family = hsh::Family::kIsotropicHsh;
  int order = 0;
  Target target = Target::kBrdf;
  std::vector<hsh::BasisIndex> index;  // K entries, (n, m, p, q)
  Eigen::MatrixXd coefficients;        // K x C
  std::vector<std::string> channels;   // C names
  double lambda = 0.0;
  std::string solver;
  // Optional: unscaled covariance (A^T W A + lambda R)^-1 (A^T W A)(...)^-1
  // of the coefficients (K x K) and the residual variance per channel, so
  // that cov_c = covariance * sigma2[c]. Empty when not computed.
  Eigen::MatrixXd covariance;
  Eigen::VectorXd sigma2;
  // Further attributes written to / read from the model file root: fit
  // statistics, condition estimate, rank, timing, provenance.
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> strings;

  int n_coefficients() const { return static_cast<int>(index.size()); }
  int n_channels() const { return static_cast<int>(coefficients.cols()); }
  // The basis the model is expressed in; checks that index() matches it
  // (a prefix or subset of the family's functions at `order`).
  std::unique_ptr<hsh::Basis> MakeBasis() const;
};

}  // namespace hshfit
