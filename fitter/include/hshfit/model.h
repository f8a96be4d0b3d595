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

// The quantity y = k(u_i, u_o) f the coefficients represent (CONVENTIONS 3,
// "Fitted quantity"; TargetFactor in model_evaluation.h gives k):
//   brdf              k = 1
//   brdf-coscos       k = cos theta_i cos theta_o
//   brdf-coscos-soft  k = c(theta_i) c(theta_o), c(theta) = sqrt(cos^2 theta + eps^2),
//                     eps = kSoftCosEps: brdf-coscos away from the horizon (at
//                     80 degrees c / cos = 1.0066), but f = y / k stays finite there,
//                     so a bounded y has a bounded directional albedo at every
//                     incidence, theta_i = 90 degrees included. The model file
//                     records eps (attribute coscos_eps).
// Evaluation always returns f.
enum class Target { kBrdf, kBrdfCosCos, kBrdfCosCosSoft };
inline constexpr double kSoftCosEps = 0.02;
std::string ToString(Target t);                     // "brdf" | "brdf-coscos" | "brdf-coscos-soft"
Target TargetFromString(const std::string& name);   // throws hsh::Error

// How the fitted quantity y (the target) follows from the linear combination
// eta = sum_j c_j B_j of the basis: identity, y = eta (a linear least-squares
// fit); log, y = exp(eta), positive by construction and still exactly
// reciprocal (fitted by Levenberg-Marquardt, log_link_fit.h). The model
// file records it as attribute link (absent: identity).
enum class Link { kIdentity, kLog };
std::string ToString(Link l);                  // "identity" | "log"
Link LinkFromString(const std::string& name);  // throws hsh::Error

// Empty when gamma is a valid theta_h warp for `family` (0 < gamma <= 1,
// and gamma = 1 unless a half/difference family), else why not.
std::string ThetaHWarpProblem(hsh::Family family, double gamma);
// Empty when `caps` are valid degree caps for `family` at `order` (none, or
// a half/difference family with caps -1 or >= 0; caps above the order
// remove nothing), else why not.
std::string DegreeCapsProblem(hsh::Family family, int order, hsh::DegreeCaps caps);

struct Model {
  hsh::Family family = hsh::Family::kIsotropicHsh;
  int order = 0;
  Target target = Target::kBrdf;
  // Warp exponent gamma of theta_h (half/difference families, basis.h;
  // attribute theta_h_warp, absent = 1 = unwarped).
  double theta_h_warp = 1.0;
  // Degree caps in theta_d and phi_d (half/difference families, basis.h;
  // attributes theta_d_order, phi_d_order, absent = -1 = none), normalised
  // as hsh::MakeBasis stores them.
  hsh::DegreeCaps caps;
  Link link = Link::kIdentity;
  std::vector<hsh::BasisIndex> index;  // K entries, (n, m, p, q)
  Eigen::MatrixXd coefficients;        // K x C
  std::vector<std::string> channels;   // C names
  double lambda = 0.0;
  std::string solver;
  // Optional: unscaled covariance (A^T W A + lambda R)^-1 (A^T W A)(...)^-1
  // of the coefficients (K x K) and the residual variance per channel, so
  // that cov_c = covariance * sigma2[c]. Empty when not computed. For the
  // log link, A is the Jacobian diag(y_hat) A at the solution (channel 0's
  // when there are several) and sigma2 the variance of y - y_hat.
  Eigen::MatrixXd covariance;
  Eigen::VectorXd sigma2;
  // Optional: the measurement noise of one new measurement of f at x, for
  // prediction intervals (fitter/src/internal/noise_model.h), C x 2, row c =
  // (a_c, b_c) of  var_noise,c(x) = a_c + b_c y_hat_c(x)^2  in the units of
  // the fitted target y (f, or f cos theta_i cos theta_o: divide by
  // (cos cos)^2 for f), whatever the link. Empty when not fitted (older model
  // files, fits from sums); strings["noise_model"] says which model was
  // chosen per channel and from what.
  Eigen::MatrixXd noise;
  // Optional: per channel the factor phi_c >= 1 on se^2 (the coefficient
  // variance) in prediction intervals, fitted to held-out residuals
  // (noise_model.h: model error growing where the prediction is poorly
  // constrained). Empty (phi = 1) when not fitted (older files, log link).
  Eigen::VectorXd se_inflation;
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
