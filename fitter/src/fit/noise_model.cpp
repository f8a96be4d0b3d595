#include "internal/noise_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hshfit/fit_target.h"
#include "hshfit/model_evaluation.h"
#include "internal/text_format.h"

namespace hshfit::internal {
namespace {

// Iteratively reweighted least squares of (1): at most this many rounds,
// stopped when (a, b) change by less than kTolerance relative (the
// log-likelihood is then flat to far below the BIC margin log S).
constexpr int kMaxRounds = 100;
constexpr double kTolerance = 1e-10;
// Relative size below which one term of (1) is dropped as rounding.
constexpr double kNegligible = 1e-9;
// Step halvings of one round before the round counts as converged.
constexpr int kMaxHalvings = 40;
// Variances are floored at this fraction of mean(z) inside the weights and
// the log-likelihood, so a relative model (a = 0) at f_hat = 0 stays finite.
constexpr double kVarianceFloor = 1e-6;

struct Affine {
  double a = 0, b = 0;
};

double Variance(const Affine& m, double g, double floor) { return std::max(m.a + m.b * g, floor); }

// Weighted least squares of z on [1, g] (weights q), with a, b >= 0: the
// unconstrained solution, else the better of the two one-parameter fits.
Affine SolveNonNegative(const Eigen::VectorXd& z, const Eigen::VectorXd& g, const Eigen::VectorXd& q) {
  const double s0 = q.sum(), s1 = q.dot(g), s2 = q.dot(g.cwiseAbs2());
  const double t0 = q.dot(z), t1 = q.dot(g.cwiseProduct(z));
  const double det = s0 * s2 - s1 * s1;
  if (det > 1e-12 * s0 * s2) {
    const Affine m{(s2 * t0 - s1 * t1) / det, (s0 * t1 - s1 * t0) / det};
    if (m.a >= 0 && m.b >= 0) return m;
  }
  auto sse = [&](const Affine& m) { return q.dot((z.array() - m.a - m.b * g.array()).square().matrix()); };
  const Affine constant{t0 / s0, 0};
  if (!(s2 > 0)) return constant;
  const Affine relative{0, std::max(t1 / s2, 0.0)};
  return sse(relative) < sse(constant) ? relative : constant;
}

double LogLikelihood(const Eigen::VectorXd& z, const Eigen::VectorXd& g, const Affine& m, double floor) {
  double ll = 0;
  for (Eigen::Index s = 0; s < z.size(); ++s) {
    const double v = Variance(m, g[s], floor);
    ll += -0.5 * (std::log(v) + z[s] / v);
  }
  return ll;
}

// The maximum-likelihood affine model: IRLS from the constant one, each
// step halved until the log-likelihood does not fall (so the result is never
// worse than the constant model it starts from, even for heavy-tailed
// residuals where plain IRLS can overshoot).
Affine FitAffine(const Eigen::VectorXd& z, const Eigen::VectorXd& g, double floor) {
  Affine m{z.mean(), 0};
  double ll = LogLikelihood(z, g, m, floor);
  Eigen::VectorXd q(z.size());
  const double gmax = g.maxCoeff();
  for (int round = 0; round < kMaxRounds; ++round) {
    for (Eigen::Index s = 0; s < z.size(); ++s) q[s] = 1.0 / (Variance(m, g[s], floor) * Variance(m, g[s], floor));
    q /= q.maxCoeff();  // scale-free weights: keeps the sums in range
    const Affine target = SolveNonNegative(z, g, q);
    Affine next = target;
    double ll_next = LogLikelihood(z, g, next, floor);
    for (int halving = 0; halving < kMaxHalvings && ll_next < ll; ++halving) {
      next = {0.5 * (next.a + m.a), 0.5 * (next.b + m.b)};  // stays >= 0: both ends are
      ll_next = LogLikelihood(z, g, next, floor);
    }
    if (ll_next < ll) break;
    const double change = std::abs(next.a - m.a) + std::abs(next.b - m.b) * gmax;
    m = next;
    ll = ll_next;
    if (change <= kTolerance * std::max(m.a + m.b * gmax, floor)) break;
  }
  return m;
}

std::string KindOf(const Affine& m) { return m.b == 0 ? "constant" : m.a == 0 ? "relative" : "affine"; }

}  // namespace

ChannelNoise FitChannelNoise(const Eigen::VectorXd& z, const Eigen::VectorXd& g, bool from_sigma, double dof) {
  ChannelNoise out;
  const Eigen::Index S = z.size();
  const double mean = S > 0 ? z.mean() : 0.0;
  if (!(mean > 0)) {  // noise-free training data (or no samples): no noise
    out.kind = "constant";
    return out;
  }
  const double floor = kVarianceFloor * mean;
  const Affine constant{mean, 0};
  const Affine affine = FitAffine(z, g, floor);
  Affine chosen = affine;
  if (!from_sigma) {
    out.ll_constant = LogLikelihood(z, g, constant, floor);
    out.ll_affine = LogLikelihood(z, g, affine, floor);
    if (!(2 * (out.ll_affine - out.ll_constant) > std::log(double(S)))) chosen = constant;
    const double scale = double(S) > dof ? double(S) / (double(S) - dof) : 1.0;
    chosen.a *= scale;
    chosen.b *= scale;
  }
  // A term below 1e-9 of the other over the samples' range is rounding (exact
  // constant or relative sigmas): dropped, so the kind says what the data are.
  const double gmax = g.maxCoeff();
  if (chosen.b * gmax < kNegligible * chosen.a) chosen.b = 0;
  if (chosen.a < kNegligible * chosen.b * gmax) chosen.a = 0;
  out.a = chosen.a;
  out.b = chosen.b;
  out.kind = KindOf(chosen);
  return out;
}

void FitNoiseModel(const Measurements& data, const FitOptions& options, FitReport* rep) {
  Model& m = rep->model;
  const bool from_sigma = options.use_sigma && data.sigma.size() > 0;
  // In the fitted target's units (y = f, or f cos theta_i cos theta_o), where
  // the fit's residuals and sigmas live (fit_target.h).
  const Eigen::MatrixXd y = TargetValues(data, options.target);
  Eigen::MatrixXd yhat = PredictBrdf(m, data.x);
  if (options.target == Target::kBrdfCosCos) yhat = CosCos(data.x).asDiagonal() * yhat;
  const int C = m.n_channels();
  m.noise.resize(C, 2);
  std::ostringstream note;
  for (int c = 0; c < C; ++c) {
    Eigen::VectorXd z(data.size());
    if (from_sigma) {
      const Eigen::VectorXd sigma_y = TargetRowWeights(data, options.target, true, c).cwiseInverse();
      z = sigma_y.cwiseAbs2();
    } else {
      z = (y.col(c) - yhat.col(c)).cwiseAbs2();
    }
    const ChannelNoise n = FitChannelNoise(z, yhat.col(c).cwiseAbs2(), from_sigma, rep->dof);
    m.noise(c, 0) = n.a;
    m.noise(c, 1) = n.b;
    note << (c ? "; " : "") << m.channels[c] << ": " << n.kind << " from " << (from_sigma ? "sigma" : "residuals")
         << " (a " << Format(n.a) << ", b " << Format(n.b);
    if (!from_sigma)
      note << ", 2 dLL " << Format(2 * (n.ll_affine - n.ll_constant)) << " vs log S "
           << Format(std::log(double(data.size())));
    note << ")";
  }
  m.strings["noise_model"] = note.str();
}

}  // namespace hshfit::internal
