// The anisotropy test: isotropic-hsh vs helmholtz-hsh of the same order,
// nested-model F test (anisotropy_test.h).
#include "hshfit/anisotropy_test.h"

#include <Eigen/QR>
#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <cmath>
#include <limits>
#include <sstream>

#include "hsh/basis.h"
#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "hshfit/model_evaluation.h"

namespace hshfit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegree = 3.14159265358979323846 / 180;
// Incidences closer to the normal than this have no meaningful azimuth.
constexpr double kMinAzimuthTheta = 1.0 * kDegree;
// Azimuths within this are the same incidence azimuth.
constexpr double kAzimuthTolerance = 1.0 * kDegree;

// Distinct incidence azimuths (circular clusters of width kAzimuthTolerance).
int CountIncidenceAzimuths(const hsh::DirectionPairs& x) {
  std::vector<double> phi;
  for (Eigen::Index s = 0; s < x.size(); ++s)
    if (x.theta_i[s] > kMinAzimuthTheta) {
      double p = std::fmod(x.phi_i[s], 2 * hsh::kPi);
      if (p < 0) p += 2 * hsh::kPi;
      phi.push_back(p);
    }
  if (phi.empty()) return 0;
  std::sort(phi.begin(), phi.end());
  int n = 1;
  for (size_t k = 1; k < phi.size(); ++k)
    if (phi[k] - phi[k - 1] > kAzimuthTolerance) ++n;
  if (n > 1 && phi.front() + 2 * hsh::kPi - phi.back() <= kAzimuthTolerance) --n;  // wrap-around
  return n;
}

double FisherUpperTail(double f, double d1, double d2) {
  if (!(f > 0)) return 1.0;
  if (!std::isfinite(f)) return 0.0;
  const boost::math::fisher_f dist(d1, d2);
  return boost::math::cdf(boost::math::complement(dist, f));
}

std::string Pct(double v) {
  std::ostringstream os;
  os.precision(3);
  os << 100 * v << " %";
  return os.str();
}

}  // namespace

AnisotropyTest TestAnisotropy(const Measurements& data, const AnisotropyOptions& options) {
  const Eigen::Index S = data.size();
  const int C = data.n_channels();
  AnisotropyTest t;
  t.order = options.order;
  if (t.order < 0) {
    for (int n = options.max_order; n >= 1; --n)
      if (hsh::BasisSize(hsh::Family::kHelmholtzHsh, n) <= S / 10) {
        t.order = n;
        break;
      }
    if (t.order < 0)
      throw hsh::Error("anisotropy test: " + std::to_string(S) + " samples are too few (helmholtz-hsh order 1 has " +
                       std::to_string(hsh::BasisSize(hsh::Family::kHelmholtzHsh, 1)) +
                       " functions and needs at least 10 samples per function)");
  }
  const auto iso = hsh::MakeBasis(hsh::Family::kIsotropicHsh, t.order);
  const auto aniso = hsh::MakeBasis(hsh::Family::kHelmholtzHsh, t.order);
  t.n_isotropic = iso->size();
  t.n_anisotropic = aniso->size();
  if (S <= t.n_anisotropic)
    throw hsh::Error("anisotropy test: " + std::to_string(S) + " samples for " + aniso->name());
  t.n_incidence_azimuths = CountIncidenceAzimuths(data.x);

  // The tested quantity y = f cos t_i cos t_o and its sigma.
  const Eigen::VectorXd cc = CosCos(data.x);
  const Eigen::MatrixXd y = cc.asDiagonal() * data.BrdfValues();
  const bool weighted = options.use_sigma && data.sigma.size() > 0;
  const Eigen::MatrixXd I = BuildDesignMatrix(*iso, data.x), H = BuildDesignMatrix(*aniso, data.x);

  double d2 = 0, yy2 = 0, p_min = 2, f_at_min = kNaN;
  for (int c = 0; c < C; ++c) {
    Eigen::VectorXd w = Eigen::VectorXd::Ones(S);  // row weights 1 / sigma_y
    if (weighted) {
      for (Eigen::Index s = 0; s < S; ++s) {
        double sig = data.Sigma(s, c) * cc[s];
        if (data.quantity == Quantity::kBrdfCos) sig /= std::cos(data.x.theta_o[s]);
        w[s] = 1.0 / sig;
      }
    }
    const Eigen::VectorXd yw = w.cwiseProduct(y.col(c));
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> ci, ch;
    ci.setThreshold(options.rank_tolerance);
    ch.setThreshold(options.rank_tolerance);
    ci.compute(w.asDiagonal() * I);
    ch.compute(w.asDiagonal() * H);
    const Eigen::VectorXd fit_i = I * ci.solve(yw), fit_h = H * ch.solve(yw);
    t.rank_isotropic = std::max(t.rank_isotropic, static_cast<int>(ci.rank()));
    t.rank_anisotropic = std::max(t.rank_anisotropic, static_cast<int>(ch.rank()));
    const long long df1 = static_cast<long long>(ch.rank()) - static_cast<long long>(ci.rank());
    const long long df2 = static_cast<long long>(S) - static_cast<long long>(ch.rank());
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
      p = FisherUpperTail(f, double(df1), double(df2));
    }
    if (p < p_min) {
      p_min = p;
      f_at_min = f;
    }
  }
  t.anisotropy_l2 = yy2 > 0 ? std::sqrt(d2 / yy2) : 0.0;
  t.f_statistic = f_at_min;
  t.p_value = p_min <= 1 ? std::min(1.0, double(C) * p_min) : kNaN;

  std::ostringstream why;
  if (t.n_incidence_azimuths < 2) {
    t.determined = false;
    why << "undetermined (treated as isotropic): every incidence direction has the same azimuth, so no two "
           "samples differ by a rotation about the normal and isotropy cannot be tested";
  } else if (t.df1 <= 0 || std::isnan(t.p_value)) {
    t.determined = false;
    why << "undetermined (treated as isotropic): the samples do not determine the anisotropic functions of "
           "helmholtz-hsh order "
        << t.order << " beyond the isotropic ones (rank " << t.rank_anisotropic << " vs " << t.rank_isotropic << ")";
  } else {
    t.determined = true;
    t.anisotropic = t.p_value < options.alpha && t.anisotropy_l2 >= options.min_effect;
    why.precision(3);
    why << (t.anisotropic ? "anisotropic" : "isotropic") << ": anisotropy_l2 " << Pct(t.anisotropy_l2)
        << ", F test of the " << t.df1 << " anisotropic functions of helmholtz-hsh order " << t.order << " p = "
        << t.p_value;
    if (!t.anisotropic)
      why << (t.p_value >= options.alpha ? " (not significant at " : " (significant, but below the effect size ")
          << (t.p_value >= options.alpha ? options.alpha : options.min_effect) << ")";
  }
  if (!t.determined) {
    t.f_statistic = kNaN;
    t.p_value = kNaN;
  }
  t.reason = why.str();
  return t;
}

}  // namespace hshfit
