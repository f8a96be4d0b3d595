// The anisotropy test: halfdiff-hsh vs halfdiff-hsh with phi_h harmonics,
// nested-model F test (anisotropy.h).
#include "hshfit/anisotropy.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "hsh/angles.h"
#include "hsh/basis.h"
#include "hsh/error.h"
#include "hsh/halfdiff.h"
#include "hshfit/cross_validation.h"
#include "hshfit/design_matrix.h"
#include "hshfit/fit_target.h"
#include "hshfit/model_evaluation.h"
#include "internal/cv_problem.h"
#include "internal/fold_systems.h"
#include "internal/nested_models.h"
#include "internal/text_format.h"

namespace hshfit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using hsh::kDegree;
// Incidences closer to the normal than this have no meaningful azimuth.
constexpr double kMinAzimuthTheta = 1.0 * kDegree;
// Incidence azimuths within this of each other count as one.
constexpr double kAzimuthTolerance = 1.0 * kDegree;

// The largest circular distance (radians, in [0, pi]) of an incidence
// azimuth from the first one, over incidences with theta_i above
// kMinAzimuthTheta; 0 when there is none.
double IncidenceAzimuthSpread(const hsh::DirectionPairs& x) {
  double first = 0, spread = 0;
  bool have = false;
  for (Eigen::Index s = 0; s < x.size(); ++s) {
    if (x.theta_i[s] <= kMinAzimuthTheta) continue;
    if (!have) {
      first = x.phi_i[s];
      have = true;
      continue;
    }
    spread = std::max(spread, std::abs(std::remainder(x.phi_i[s] - first, 2 * hsh::kPi)));
  }
  return spread;
}

// Held-out weighted squared errors, per sample, of the least-squares fits
// (pseudo-inverse of the training normal equations) of the first P_small
// columns of Aw and of all its columns to yw, added into *err_small and
// *err_all (S). One split into folds serves both: the small model's fold
// systems are the leading blocks of the large one's.
void NestedHeldOutErrors(const Eigen::MatrixXd& Aw, Eigen::Index P_small, const Eigen::VectorXd& yw,
                         const std::vector<int>& fold, int n_folds, Eigen::VectorXd* err_small,
                         Eigen::VectorXd* err_all) {
  const Eigen::Index S = Aw.rows();
  std::vector<std::vector<Eigen::Index>> rows(n_folds);
  for (Eigen::Index s = 0; s < S; ++s) rows[fold[s]].push_back(s);
  const internal::FoldSystems f = internal::SplitIntoFolds(Aw, yw, rows);
  for (int k = 0; k < n_folds; ++k) {
    const Eigen::MatrixXd G = f.G_total - f.G[k], B = f.B_total - f.B[k];
    for (const auto& [P, err] : {std::pair{P_small, err_small}, std::pair{Aw.cols(), err_all}}) {
      const Eigen::MatrixXd c =
          internal::SolvePenalised(G.topLeftCorner(P, P), Eigen::VectorXd::Zero(P), B.topRows(P));
      const Eigen::VectorXd e = f.Y[k] - f.A[k].leftCols(P) * c;
      for (size_t r = 0; r < rows[k].size(); ++r) (*err)[rows[k][r]] += e[r] * e[r];
    }
  }
}

// Size of H at order n.
int HarmonicSize(int n, const AnisotropyOptions& o) {
  const auto b = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, n);
  int m = 0;
  for (const auto& i : b->index()) m += i.p <= o.harmonic_max_p;
  return b->size() + 2 * o.harmonics * m;
}

}  // namespace

AnisotropyTest TestAnisotropy(const Measurements& data, const AnisotropyOptions& options) {
  const Eigen::Index S = data.size();
  const int C = data.n_channels();
  AnisotropyTest t;
  t.order = options.order;
  if (t.order < 0) {
    for (int n = options.max_order; n >= 1; --n)
      if (HarmonicSize(n, options) <= S / 10) {
        t.order = n;
        break;
      }
    if (t.order < 0)
      throw hsh::Error("anisotropy test: " + std::to_string(S) + " samples are too few (order 1 has " +
                       std::to_string(HarmonicSize(1, options)) +
                       " functions and needs at least 10 samples per function)");
  }
  const auto iso = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, t.order);
  t.n_isotropic = iso->size();
  t.azimuth_spread = IncidenceAzimuthSpread(data.x);

  // The tested quantity y = f cos t_i cos t_o and its sigma.
  const Eigen::MatrixXd y = TargetValues(data, Target::kBrdfCosCos);
  const bool weighted = options.use_sigma && data.sigma.size() > 0;
  const Eigen::MatrixXd I = BuildDesignMatrix(*iso, data.x);
  // H = [I, M sin^k(theta_h) cos(k phi_h), M sin^k(theta_h) sin(k phi_h), k = 1..K]
  // with M the functions of I of theta_d order p <= harmonic_max_p.
  std::vector<int> mult;
  for (int j = 0; j < iso->size(); ++j)
    if (iso->index()[j].p <= options.harmonic_max_p) mult.push_back(j);
  const Eigen::Index P = I.cols(), Pm = static_cast<Eigen::Index>(mult.size());
  Eigen::MatrixXd H(S, P + 2 * options.harmonics * Pm);
  {
    const hsh::HalfDiffBatch hd = hsh::ToHalfDiff(data.x);
    H.leftCols(P) = I;
    for (int k = 1; k <= options.harmonics; ++k) {
      for (Eigen::Index s = 0; s < S; ++s) {
        const double a = std::pow(std::sin(hd.theta_h[s]), k);
        const double c = a * std::cos(k * hd.phi_h[s]), sn = a * std::sin(k * hd.phi_h[s]);
        for (Eigen::Index j = 0; j < Pm; ++j) {
          H(s, P + (2 * (k - 1)) * Pm + j) = c * I(s, mult[j]);
          H(s, P + (2 * (k - 1) + 1) * Pm + j) = sn * I(s, mult[j]);
        }
      }
    }
  }
  t.n_anisotropic = static_cast<int>(H.cols());
  if (S <= t.n_anisotropic)
    throw hsh::Error("anisotropy test: " + std::to_string(S) + " samples for " + std::to_string(t.n_anisotropic) +
                     " functions");

  // Random folds for the held-out comparison.
  int n_folds = 0;
  const std::vector<int> fold = MakeFolds(data.x, FoldKind::kRandom, options.folds, false, options.seed, &n_folds);
  Eigen::VectorXd e_i = Eigen::VectorXd::Zero(S), e_h = Eigen::VectorXd::Zero(S);

  double d2 = 0, yy2 = 0, p_min = 2, f_at_min = kNaN;
  for (int c = 0; c < C; ++c) {
    // Row weights 1 / sigma_y of the tested quantity y = f cos t_i cos t_o.
    const Eigen::VectorXd w =
        weighted ? TargetRowWeights(data, Target::kBrdfCosCos, true, c) : Eigen::VectorXd::Ones(S).eval();
    const Eigen::VectorXd yw = w.cwiseProduct(y.col(c));
    // I is H's first P columns: both models' held-out errors from one split
    // into folds, both fits from one R factor (nested_models.h).
    const Eigen::MatrixXd Hw_own = weighted ? Eigen::MatrixXd(w.asDiagonal() * H) : Eigen::MatrixXd();
    const Eigen::MatrixXd& Hw = weighted ? Hw_own : H;
    NestedHeldOutErrors(Hw, P, yw, fold, n_folds, &e_i, &e_h);
    const auto [ci, ch] = internal::SolveNestedCodsOfTall(Hw, P, yw, options.rank_tolerance);
    const Eigen::VectorXd fit_i = I * ci.coefficients, fit_h = H * ch.coefficients;
    t.rank_isotropic = std::max(t.rank_isotropic, ci.rank);
    t.rank_anisotropic = std::max(t.rank_anisotropic, ch.rank);
    const long long df1 = static_cast<long long>(ch.rank) - static_cast<long long>(ci.rank);
    const long long df2 = static_cast<long long>(S) - static_cast<long long>(ch.rank);
    t.df1 = df1;
    t.df2 = df2;
    const double rss_i = (w.cwiseProduct(y.col(c) - fit_i)).squaredNorm();
    const double rss_h = (w.cwiseProduct(y.col(c) - fit_h)).squaredNorm();
    d2 += (fit_h - fit_i).squaredNorm();
    yy2 += y.col(c).squaredNorm();
    if (df1 <= 0 || df2 <= 0) continue;
    const double delta = std::max(0.0, rss_i - rss_h);
    double f, p;
    if (rss_h <= 0) {
      f = delta > 0 ? std::numeric_limits<double>::infinity() : 0.0;
      p = delta > 0 ? 0.0 : 1.0;
    } else {
      f = (delta / double(df1)) / (rss_h / double(df2));
      p = internal::FisherUpperTail(f, double(df1), double(df2));
    }
    if (p < p_min) {
      p_min = p;
      f_at_min = f;
    }
  }
  t.anisotropy_l2 = yy2 > 0 ? std::sqrt(d2 / yy2) : 0.0;
  // The most significant channel's F test (none when no channel had df1, df2 > 0).
  t.p_value = p_min <= 1 ? p_min : kNaN;
  t.f_statistic = p_min <= 1 ? f_at_min : kNaN;
  {
    // Paired comparison over samples: delta_s = e_I,s - e_H,s (held-out
    // squared errors summed over channels), z = mean / (sd / sqrt(S)).
    const double si = e_i.sum(), sh = e_h.sum();
    t.cv_gain = si > 0 ? 1.0 - sh / si : 0.0;
    const Eigen::VectorXd delta = e_i - e_h;
    const double mean = delta.mean();
    const double sd = std::sqrt((delta.array() - mean).square().sum() / double(std::max<Eigen::Index>(S - 1, 1)));
    t.cv_z = sd > 0 ? mean / (sd / std::sqrt(double(S))) : (mean > 0 ? std::numeric_limits<double>::infinity() : 0.0);
    t.cv_p_value = 0.5 * std::erfc(t.cv_z / std::sqrt(2.0));
    t.n_folds = n_folds;
  }
  std::ostringstream why;
  if (t.azimuth_spread <= kAzimuthTolerance) {
    t.determined = false;
    why << "undetermined (treated as isotropic): every incidence direction has the same azimuth, so no two "
           "samples differ by a rotation about the normal and isotropy cannot be tested";
  } else if (t.df1 <= 0 || std::isnan(t.p_value)) {
    t.determined = false;
    why << "undetermined (treated as isotropic): the samples do not determine the anisotropic functions of "
           "order "
        << t.order << " beyond the isotropic ones (rank " << t.rank_anisotropic << " vs " << t.rank_isotropic << ")";
  } else {
    t.determined = true;
    t.anisotropic = t.cv_p_value < options.alpha && t.cv_gain >= options.min_gain;
    why.precision(3);
    why << (t.anisotropic ? "anisotropic" : "isotropic") << ": the " << t.df1
        << " anisotropic functions (halfdiff-hsh order " << t.order << " times phi_h harmonics <= "
        << options.harmonics << ") lower the held-out error energy by " << internal::Percent(t.cv_gain) << " (" << t.n_folds
        << "-fold, paired z " << t.cv_z << ", p = " << t.cv_p_value << ")";
    if (!t.anisotropic)
      why << (t.cv_p_value >= options.alpha ? ", not significant at " : ", below the effect size ")
          << (t.cv_p_value >= options.alpha ? options.alpha : options.min_gain);
    why << "; in-sample anisotropy_l2 " << internal::Percent(t.anisotropy_l2) << ", F test p = " << t.p_value;
  }
  if (!t.determined) {
    t.f_statistic = kNaN;
    t.p_value = kNaN;
  }
  t.reason = why.str();
  return t;
}

}  // namespace hshfit
