#include "internal/noise_model.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "hshfit/fit_target.h"
#include "hshfit/model_evaluation.h"
#include "internal/held_out_residuals.h"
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

// Variance models v_s = o_s + X_s theta (theta >= 0, X with at most a few
// columns), Gaussian log-likelihood LL = -1/2 sum_s (log v_s + z_s / v_s).
// Variances are floored at `floor` inside the weights and LL.
Eigen::VectorXd Variances(const Eigen::VectorXd& o, const Eigen::MatrixXd& X, const Eigen::VectorXd& theta,
                          double floor) {
  return (o + X * theta).cwiseMax(floor);
}

double LogLikelihood(const Eigen::VectorXd& z, const Eigen::VectorXd& v) {
  return -0.5 * (v.array().log() + z.array() / v.array()).sum();
}

// Weighted least squares of d on X (weights q) with theta >= 0: the best
// (least weighted squared error) of the unconstrained solutions on every
// subset of the columns that are feasible, which is the non-negative least
// squares solution (its support's unconstrained solution is feasible and no
// feasible point does better).
Eigen::VectorXd SolveNonNegative(const Eigen::VectorXd& d, const Eigen::MatrixXd& X, const Eigen::VectorXd& q) {
  const int p = static_cast<int>(X.cols());
  const Eigen::MatrixXd XtQ = X.transpose() * q.asDiagonal();
  const Eigen::MatrixXd M = XtQ * X;
  const Eigen::VectorXd t = XtQ * d;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(p);
  Eigen::VectorXd best = zero;
  double best_sse = q.dot(d.cwiseAbs2());
  for (int mask = 1; mask < (1 << p); ++mask) {
    std::vector<int> cols;
    for (int j = 0; j < p; ++j)
      if (mask & (1 << j)) cols.push_back(j);
    const int n = static_cast<int>(cols.size());
    Eigen::MatrixXd Ms(n, n);
    Eigen::VectorXd ts(n);
    for (int i = 0; i < n; ++i) {
      ts[i] = t[cols[i]];
      for (int j = 0; j < n; ++j) Ms(i, j) = M(cols[i], cols[j]);
    }
    // A (nearly) singular subset is skipped: a smaller subset spans the same.
    const Eigen::VectorXd scale = Ms.diagonal().cwiseSqrt().cwiseInverse();
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(scale.asDiagonal() * Ms * scale.asDiagonal());
    if (!(ldlt.rcond() > 1e-12)) continue;
    const Eigen::VectorXd sol = scale.asDiagonal() * ldlt.solve(scale.asDiagonal() * ts);
    if ((sol.array() < 0).any() || !sol.allFinite()) continue;
    Eigen::VectorXd theta = zero;
    for (int i = 0; i < n; ++i) theta[cols[i]] = sol[i];
    const double sse = q.dot((d - X * theta).cwiseAbs2());
    if (sse < best_sse) {
      best_sse = sse;
      best = theta;
    }
  }
  return best;
}

// The maximum-likelihood theta: iteratively reweighted least squares of
// z - o on X with weights 1 / v_s^2 (the Gaussian score equations) from
// theta0, each step halved until LL does not fall (so the result is never
// worse than theta0, even for heavy-tailed residuals where plain IRLS can
// overshoot).
Eigen::VectorXd FitMaxLikelihood(const Eigen::VectorXd& z, const Eigen::VectorXd& o, const Eigen::MatrixXd& X,
                                 Eigen::VectorXd theta, double floor) {
  Eigen::VectorXd v = Variances(o, X, theta, floor);
  double ll = LogLikelihood(z, v);
  const Eigen::VectorXd xmax = X.colwise().maxCoeff().transpose().cwiseMax(0.0);
  const Eigen::VectorXd d = z - o;
  for (int round = 0; round < kMaxRounds; ++round) {
    Eigen::VectorXd q = v.cwiseAbs2().cwiseInverse();
    q /= q.maxCoeff();  // scale-free weights: keeps the sums in range
    Eigen::VectorXd next = SolveNonNegative(d, X, q);
    double ll_next = LogLikelihood(z, Variances(o, X, next, floor));
    for (int halving = 0; halving < kMaxHalvings && ll_next < ll; ++halving) {
      next = 0.5 * (next + theta);  // stays >= 0: both ends are
      ll_next = LogLikelihood(z, Variances(o, X, next, floor));
    }
    if (ll_next < ll) break;
    const double change = (next - theta).cwiseAbs().dot(xmax);
    theta = next;
    v = Variances(o, X, theta, floor);
    ll = ll_next;
    if (change <= kTolerance * std::max(theta.dot(xmax), floor)) break;
  }
  return theta;
}

struct Affine {
  double a = 0, b = 0;
};

Eigen::MatrixXd Columns(const Eigen::VectorXd& g) {
  Eigen::MatrixXd X(g.size(), 2);
  X << Eigen::VectorXd::Ones(g.size()), g;
  return X;
}

double LogLikelihood(const Eigen::VectorXd& z, const Eigen::VectorXd& g, const Affine& m, double floor) {
  return LogLikelihood(z, Variances(Eigen::VectorXd::Zero(z.size()), Columns(g), Eigen::Vector2d(m.a, m.b), floor));
}

// The maximum-likelihood affine model, from the constant one.
Affine FitAffine(const Eigen::VectorXd& z, const Eigen::VectorXd& g, double floor) {
  const Eigen::VectorXd theta =
      FitMaxLikelihood(z, Eigen::VectorXd::Zero(z.size()), Columns(g), Eigen::Vector2d(z.mean(), 0), floor);
  return {theta[0], theta[1]};
}

std::string KindOf(const Affine& m) { return m.b == 0 ? "constant" : m.a == 0 ? "relative" : "affine"; }

// Records `chosen` in *out. A term below 1e-9 of the other over the samples'
// range (g) is rounding (exact constant or relative sigmas): dropped, so the
// kind says what the data are.
void SetChosen(Affine chosen, const Eigen::VectorXd& g, ChannelNoise* out) {
  const double gmax = g.maxCoeff();
  if (chosen.b * gmax < kNegligible * chosen.a) chosen.b = 0;
  if (chosen.a < kNegligible * chosen.b * gmax) chosen.a = 0;
  out->a = chosen.a;
  out->b = chosen.b;
  out->kind = KindOf(chosen);
}

// FitChannelNoiseHeldOut with sigmas given: their model a + b y_hat^2 is
// kept, and the held-out residuals choose by BIC (LL - k/2 log S) between
// none, an excess a' + b' y_hat^2 (k = 2), phi (k = 1) and both (k = 3).
ChannelNoise HeldOutWithSigma(const Eigen::VectorXd& z, const Eigen::VectorXd& g, const Eigen::VectorXd& h,
                              double sigma2, const ChannelNoise& sigma, double floor) {
  const Eigen::Index S = z.size();
  const double logS = std::log(double(S));
  const Eigen::VectorXd offset = (sigma.a + sigma.b * g.array()).matrix(), nominal = sigma2 * h;
  const Eigen::MatrixXd Xe = Columns(g), Xp = h;
  Eigen::MatrixXd Xb(S, 3);
  Xb << Xe, h;
  const Eigen::VectorXd e = FitMaxLikelihood(z, offset + nominal, Xe, Eigen::Vector2d::Zero(), floor);
  const Eigen::VectorXd p = FitMaxLikelihood(z, offset, Xp, Eigen::VectorXd::Constant(1, sigma2), floor);
  const Eigen::VectorXd b = FitMaxLikelihood(z, offset, Xb, Eigen::Vector3d(e[0], e[1], sigma2), floor);
  const double ll_none = LogLikelihood(z, Variances(offset + nominal, Xe, Eigen::Vector2d::Zero(), floor));
  const double ll_excess = LogLikelihood(z, Variances(offset + nominal, Xe, e, floor));
  const bool p_ok = p[0] > sigma2, b_ok = b[2] > sigma2;  // phi > 1 only
  const double ll_phi = p_ok ? LogLikelihood(z, Variances(offset, Xp, p, floor)) : ll_none;
  const double ll_both = b_ok ? LogLikelihood(z, Variances(offset, Xb, b, floor)) : ll_excess;
  const double score[4] = {ll_none, ll_excess - logS, ll_phi - 0.5 * logS, ll_both - 1.5 * logS};
  const int best = int(std::max_element(score, score + 4) - score);
  ChannelNoise out = sigma;
  out.ll_nominal = std::max(ll_none, ll_excess);
  out.ll_inflated = std::max(ll_phi, ll_both);
  if (best == 1 || best == 3) {
    out.a += best == 1 ? e[0] : b[0];
    out.b += best == 1 ? e[1] : b[1];
    out.kind += " + excess";
  }
  if (best == 2 && p_ok) out.inflation = p[0] / sigma2;
  if (best == 3 && b_ok) out.inflation = b[2] / sigma2;
  return out;
}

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
  SetChosen(chosen, g, &out);
  return out;
}

ChannelNoise FitChannelNoiseHeldOut(const Eigen::VectorXd& z, const Eigen::VectorXd& g, const Eigen::VectorXd& h,
                                    double sigma2, const ChannelNoise* from_sigma) {
  const Eigen::Index S = z.size();
  const double mean = S > 0 ? z.mean() : 0.0;
  if (!(mean > 0) || !(sigma2 > 0)) {  // noise-free training data (or no samples): no noise
    ChannelNoise out;
    if (from_sigma) out = *from_sigma;
    else out.kind = "constant";
    return out;
  }
  const double floor = kVarianceFloor * mean;
  if (from_sigma) return HeldOutWithSigma(z, g, h, sigma2, *from_sigma, floor);
  const Eigen::VectorXd nominal = sigma2 * h;
  ChannelNoise out;
  // Constant vs affine noise at the nominal coefficient variance (sigma2 h),
  // by the BIC test as for training residuals.
  const Eigen::MatrixXd X1 = Eigen::MatrixXd::Ones(S, 1), X2 = Columns(g);
  const Eigen::VectorXd c1 =
      FitMaxLikelihood(z, nominal, X1, Eigen::VectorXd::Constant(1, std::max((z - nominal).mean(), floor)), floor);
  const Eigen::VectorXd c2 = FitMaxLikelihood(z, nominal, X2, Eigen::Vector2d(c1[0], 0), floor);
  out.ll_constant = LogLikelihood(z, Variances(nominal, X1, c1, floor));
  out.ll_affine = LogLikelihood(z, Variances(nominal, X2, c2, floor));
  const bool affine = 2 * (out.ll_affine - out.ll_constant) > std::log(double(S));
  const Eigen::MatrixXd& X = affine ? X2 : X1;
  Eigen::VectorXd theta = affine ? c2 : c1;
  // The model-error alternative: the factor on h free (nominal: sigma2).
  Eigen::MatrixXd Xd(S, X.cols() + 1);
  Xd << X, h;
  Eigen::VectorXd start(theta.size() + 1);
  start << theta, sigma2;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(S);
  const Eigen::VectorXd td = FitMaxLikelihood(z, zero, Xd, start, floor);
  out.ll_nominal = affine ? out.ll_affine : out.ll_constant;
  out.ll_inflated = LogLikelihood(z, Variances(zero, Xd, td, floor));
  const double d = td[td.size() - 1];
  if (2 * (out.ll_inflated - out.ll_nominal) > std::log(double(S)) && d > sigma2) {
    out.inflation = d / sigma2;
    theta = td.head(theta.size());
  }
  SetChosen({theta[0], affine ? theta[1] : 0.0}, g, &out);
  return out;
}

void FitNoiseModel(const Measurements& data, const FitOptions& options, FitReport* rep) {
  Model& m = rep->model;
  const bool from_sigma = options.use_sigma && data.sigma.size() > 0;
  // In the fitted target's units (y = k f, fit_target.h), where the fit's
  // residuals and sigmas live.
  const Eigen::MatrixXd y = TargetValues(data, options.target);
  Eigen::MatrixXd yhat = PredictBrdf(m, data.x);
  if (options.target != Target::kBrdf) yhat = TargetFactor(data.x, options.target).asDiagonal() * yhat;
  const int C = m.n_channels();
  // Held-out residuals (held_out_residuals.h) for a linear fit whose
  // coefficient uncertainty is known.
  HeldOutResiduals held;
  const bool has_covariance = m.covariance.rows() == m.n_coefficients() && m.sigma2.size() == C;
  if (options.held_out_noise && options.link != Link::kLog && has_covariance)
    held = CrossValidatedResiduals(data, options, m);
  const bool use_held = held.residual.size() > 0;
  m.noise.resize(C, 2);
  if (use_held) m.se_inflation = Eigen::VectorXd::Ones(C);
  else m.se_inflation.resize(0);
  std::ostringstream note;
  for (int c = 0; c < C; ++c) {
    const Eigen::VectorXd g = yhat.col(c).cwiseAbs2();
    ChannelNoise n;
    if (from_sigma) {
      const Eigen::VectorXd sigma_y = TargetRowWeights(data, options.target, true, c).cwiseInverse();
      n = FitChannelNoise(sigma_y.cwiseAbs2(), g, true, rep->dof);
    }
    if (use_held) {
      const ChannelNoise sig = n;
      n = FitChannelNoiseHeldOut(held.residual.col(c).cwiseAbs2(), g, held.leverage, m.sigma2[c],
                                 from_sigma ? &sig : nullptr);
      m.se_inflation[c] = n.inflation;
    } else if (!from_sigma) {
      n = FitChannelNoise((y.col(c) - yhat.col(c)).cwiseAbs2(), g, false, rep->dof);
    }
    m.noise(c, 0) = n.a;
    m.noise(c, 1) = n.b;
    note << (c ? "; " : "") << m.channels[c] << ": " << n.kind << " from "
         << (from_sigma ? "sigma" : use_held ? "held-out residuals" : "residuals") << " (a " << Format(n.a) << ", b "
         << Format(n.b);
    if (!from_sigma)
      note << ", 2 dLL " << Format(2 * (n.ll_affine - n.ll_constant)) << " vs log S "
           << Format(std::log(double(data.size())));
    note << ")";
    if (use_held)
      note << ", coefficient variance x " << Format(n.inflation) << " (model error: 2 dLL "
           << Format(2 * (n.ll_inflated - n.ll_nominal)) << ")";
  }
  // phi is estimated from the held-out incidences: its error is that of a
  // variance from n_incidences groups, n_incidences - 1 degrees of freedom
  // (the intervals' Welch-Satterthwaite quantile, model_evaluation.h).
  m.numbers.erase("se_inflation_dof");
  if (use_held && held.n_incidences >= 2) m.numbers["se_inflation_dof"] = held.n_incidences - 1;
  if (use_held) note << "; held out: " << held.folds;
  else if (!held.why_not.empty()) note << "; no held-out residuals: " << held.why_not;
  m.strings["noise_model"] = note.str();
}

}  // namespace hshfit::internal
