// Stability study (issue 7, item 2): where the fitting methods fail.
//
// Prints CSV sections to stdout, each introduced by a line "#section NAME"
// and ended by a blank line; "#meta KEY VALUE" lines carry settings. The
// report script tools/stability_study.py runs this program and turns the
// sections into docs/STABILITY.md and docs/figures/stability_*.png.
//
//   stability_study [--quick] [--only a,b,...]
//
// Sections (experiment letters as in the report):
//   a condition      2-norm condition of the design A (singular values by
//                    Eigen's BDCSVD) and of the formed normal matrix A^T A
//                    (eigenvalues), per family, sampling and order.
//   b accuracy       zero-residual problems y = A c* with a known c*:
//                    ||c - c*|| / ||c*|| per solver against kappa(A).
//   c regularisation ridge and smoothness paths on rank-deficient designs:
//                    error on fresh samples away from the measured incidences.
//   d basis_eval     T_n^m and R_n^l by the recurrences and by the factorial
//                    formulas against a 50/100-digit reference.
//   e outliers       plain least squares against Huber and Cauchy losses.
//   f grazing        fresh error by bin of theta_i (of the pair ordered so
//                    that theta_i >= theta_o), training with and without
//                    grazing samples.
#include <Eigen/Dense>
#include <Eigen/SVD>
#include <boost/multiprecision/cpp_bin_float.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "hsh/basis.h"
#include "hsh/error.h"
#include "hsh/family.h"
#include "hsh/legendre.h"
#include "hsh/zernike.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/corruption.h"
#include "hshfit/design_matrix.h"
#include "hshfit/fit.h"
#include "hshfit/measurements.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/regularisation.h"
#include "hshfit/sampling.h"
#include "hshfit/solver.h"

namespace {

using hsh::DirectionPairs;
using hsh::Family;
using hsh::kPi;
using hshfit::Sampling;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kDeg = kPi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Config {
  bool quick = false;
  std::set<std::string> only;
  bool Runs(const std::string& s) const { return only.empty() || only.count(s) > 0; }
};

std::string G(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void Section(const std::string& name, const std::string& header) {
  std::printf("#section %s\n%s\n", name.c_str(), header.c_str());
}
void EndSection() { std::printf("\n"); std::fflush(stdout); }
void Meta(const std::string& key, const std::string& value) {
  std::printf("#meta %s %s\n", key.c_str(), value.c_str());
}

// ---------------------------------------------------------------- samplers

// Uniform pairs (in solid angle) with both polar angles <= max_theta, by
// rejection from UniformHemisphere.
DirectionPairs CappedUniform(int count, double max_theta, std::uint64_t seed) {
  hshfit::Rng rng(seed);
  DirectionPairs x(count);
  for (int s = 0; s < count;) {
    const hsh::Direction a = hshfit::UniformHemisphere(rng), b = hshfit::UniformHemisphere(rng);
    if (a.theta <= max_theta && b.theta <= max_theta) x.set(s++, a, b);
  }
  return x;
}

// Uniform pairs with theta_i >= min_theta_i (u_o anywhere on the hemisphere).
DirectionPairs GrazingOnly(int count, double min_theta_i, std::uint64_t seed) {
  hshfit::Rng rng(seed);
  DirectionPairs x(count);
  for (int s = 0; s < count;) {
    const hsh::Direction a = hshfit::UniformHemisphere(rng), b = hshfit::UniformHemisphere(rng);
    if (a.theta >= min_theta_i) x.set(s++, a, b);
  }
  return x;
}

DirectionPairs Uniform(int count, std::uint64_t seed) {
  hshfit::SamplingOptions o;
  o.count = count;
  o.seed = seed;
  return hshfit::Sample(Sampling::kUniform, o);
}

// The library samplers as used in experiment (a): random samplers get
// max(4000, 4P) pairs; the grids use the library defaults except inplane,
// whose theta_o grid is refined to 90 midpoints (6 x 90 x 2 = 1080 pairs),
// so that it is limited by its geometry rather than its size.
hshfit::SamplingOptions StudyOptions(Sampling s, int P) {
  hshfit::SamplingOptions o;
  o.count = std::max(4000, 4 * P);
  o.seed = 1;
  if (s == Sampling::kInPlane) o.n_theta_o = 90;
  return o;
}

Eigen::VectorXd Mask(const DirectionPairs& x, double max_theta) {
  VectorXd m(x.size());
  for (Eigen::Index s = 0; s < x.size(); ++s)
    m[s] = (x.theta_i[s] <= max_theta && x.theta_o[s] <= max_theta) ? 1.0 : 0.0;
  return m;
}

// ---------------------------------------------------------------- measures

// ||pred - truth|| / ||truth|| over samples with mask > 0.
double Nrmse(const VectorXd& pred, const VectorXd& truth, const VectorXd& mask) {
  double num = 0, den = 0;
  for (Eigen::Index s = 0; s < pred.size(); ++s) {
    if (mask[s] <= 0) continue;
    num += (pred[s] - truth[s]) * (pred[s] - truth[s]);
    den += truth[s] * truth[s];
  }
  return den > 0 ? std::sqrt(num / den) : kNaN;
}

// sqrt(mean(((pred - truth) / truth)^2)) over samples with mask > 0, truth > 0.
double RelRms(const VectorXd& pred, const VectorXd& truth, const VectorXd& mask) {
  double sum = 0;
  long n = 0;
  for (Eigen::Index s = 0; s < pred.size(); ++s) {
    if (mask[s] <= 0 || !(truth[s] > 0)) continue;
    const double r = (pred[s] - truth[s]) / truth[s];
    sum += r * r;
    ++n;
  }
  return n ? std::sqrt(sum / n) : kNaN;
}

// Median of |pred - truth| / truth over the same samples.
double MedianRel(const VectorXd& pred, const VectorXd& truth, const VectorXd& mask) {
  std::vector<double> r;
  for (Eigen::Index s = 0; s < pred.size(); ++s)
    if (mask[s] > 0 && truth[s] > 0) r.push_back(std::abs(pred[s] - truth[s]) / truth[s]);
  if (r.empty()) return kNaN;
  std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
  return r[r.size() / 2];
}

struct Conditioning {
  double kappa = kNaN;         // sigma_max / sigma_min of A (inf if sigma_min = 0 or S < P)
  double kappa_normal = kNaN;  // lambda_max / lambda_min of the formed A^T A (inf if lambda_min <= 0)
  int rank = 0;                // singular values > 1e-10 sigma_max
};

// 2-norm condition of A from its singular values (BDCSVD, values only: each
// has absolute error ~ eps sigma_max, so kappa is resolved to ~1e15), and of
// the normal matrix formed in double (its computed eigenvalues carry
// absolute errors ~ eps lambda_max, so the computed kappa saturates near
// 1/eps however large the true kappa^2 is).
Conditioning Condition(const MatrixXd& A) {
  Conditioning c;
  const Eigen::BDCSVD<MatrixXd> svd(A);
  const VectorXd sv = svd.singularValues();
  const double smax = sv.maxCoeff();
  const double smin = A.rows() < A.cols() ? 0.0 : sv.minCoeff();
  c.kappa = smin > 0 ? smax / smin : kInf;
  c.rank = static_cast<int>((sv.array() > 1e-10 * smax).count());
  const MatrixXd Gm = hshfit::Gram(A);
  const Eigen::SelfAdjointEigenSolver<MatrixXd> es(Gm, Eigen::EigenvaluesOnly);
  const double lmax = es.eigenvalues().maxCoeff(), lmin = es.eigenvalues().minCoeff();
  c.kappa_normal = lmin > 0 ? lmax / lmin : kInf;
  return c;
}

hshfit::Measurements MakeData(const DirectionPairs& x, const VectorXd& v) {
  hshfit::Measurements m;
  m.x = x;
  m.value = v;
  m.channels = {"f"};
  m.source = "stability_study";
  return m;
}

hshfit::FitOptions PlainFitOptions(Family family, int order) {
  hshfit::FitOptions o;
  o.family = family;
  o.order = order;
  o.covariance = false;
  o.physical_checks = false;
  o.nonreciprocal_check = false;
  return o;
}

// ------------------------------------------------- (a) condition vs order

void ConditionStudy(const Config& cfg) {
  struct FamilyOrders {
    Family family;
    std::vector<int> orders;
  };
  std::vector<FamilyOrders> fams;
  if (cfg.quick) {
    fams = {{Family::kIsotropicHsh, {1, 2, 3, 4, 5, 6}},
            {Family::kZernikeIso, {2, 4, 6}},
            {Family::kHelmholtzHsh, {1, 2}}};
  } else {
    fams = {{Family::kIsotropicHsh, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 16}},
            {Family::kZernikeIso, {0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 14, 16, 18, 20}},
            {Family::kHelmholtzHsh, {0, 1, 2, 3, 4, 5, 6}}};
  }
  const std::vector<Sampling> samplings = {Sampling::kUniform, Sampling::kGonio, Sampling::kInPlane,
                                           Sampling::kHoled, Sampling::kFewIncidence};
  Section("condition", "family,sampling,order,P,S,kappa,kappa_normal,rank");
  for (const auto& f : fams) {
    for (int order : f.orders) {
      const auto basis = hsh::MakeBasis(f.family, order);
      for (Sampling s : samplings) {
        const DirectionPairs x = hshfit::Sample(s, StudyOptions(s, basis->size()));
        const MatrixXd A = hshfit::BuildDesignMatrix(*basis, x);
        const Conditioning c = Condition(A);
        std::printf("%s,%s,%d,%d,%ld,%s,%s,%d\n", hsh::ToString(f.family).c_str(),
                    hshfit::ToString(s).c_str(), order, basis->size(), static_cast<long>(x.size()),
                    G(c.kappa).c_str(), G(c.kappa_normal).c_str(), c.rank);
        std::fflush(stdout);
      }
    }
  }
  EndSection();
}

// ----------------------------------------- (b) accuracy lost against kappa

void AccuracyStudy(const Config& cfg) {
  // Designs whose condition grows with the order: uniform (the baseline),
  // both angles capped at 60 or 45 degrees (the basis extrapolated over the
  // rest of the hemisphere), grazing-only incidence (theta_i >= 75 degrees),
  // and the library's holed grid with dense incidences 0:5:60 degrees.
  struct Kind {
    std::string name;
    std::function<DirectionPairs(int)> make;
  };
  std::vector<Kind> kinds = {
      {"uniform", [](int S) { return Uniform(S, 11); }},
      {"cap60", [](int S) { return CappedUniform(S, 60 * kDeg, 12); }},
      {"cap45", [](int S) { return CappedUniform(S, 45 * kDeg, 13); }},
      {"grazing-only", [](int S) { return GrazingOnly(S, 75 * kDeg, 14); }},
      {"holed", [](int) {
         hshfit::SamplingOptions o;
         o.theta_i.clear();
         for (int k = 0; k <= 12; ++k) o.theta_i.push_back(5.0 * k * kDeg);
         return hshfit::Sample(Sampling::kHoled, o);
       }},
  };
  std::vector<int> orders = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  if (cfg.quick) {
    kinds = {kinds[0], kinds[2]};
    orders = {2, 4, 6};
  }
  const std::vector<std::pair<std::string, hshfit::SolverOptions>> solvers = [] {
    std::vector<std::pair<std::string, hshfit::SolverOptions>> v;
    for (const char* name : {"llt", "ldlt", "qr", "colpiv-qr", "cod", "svd"}) {
      hshfit::SolverOptions o;
      o.solver = hshfit::SolverFromString(name);
      v.push_back({name, o});
    }
    hshfit::SolverOptions tight;  // svd with a truncation below the reachable kappa
    tight.solver = hshfit::Solver::kSvd;
    tight.rcond = 1e-15;
    v.push_back({"svd-rcond1e-15", tight});
    return v;
  }();
  const Family family = Family::kIsotropicHsh;
  const DirectionPairs fresh = Uniform(cfg.quick ? 2000 : 5000, 99);
  Meta("accuracy_family", hsh::ToString(family));
  Section("accuracy", "design,order,P,S,kappa,kappa_normal,solver,status,coef_err,resid_err,fresh_err");
  for (const Kind& k : kinds) {
    for (int order : orders) {
      const auto basis = hsh::MakeBasis(family, order);
      const int P = basis->size();
      const DirectionPairs x = k.make(std::max(1500, 4 * P));
      const MatrixXd A = hshfit::BuildDesignMatrix(*basis, x);
      const MatrixXd Af = hshfit::BuildDesignMatrix(*basis, fresh);
      const Conditioning c = Condition(A);
      hshfit::Rng rng(7 + order);
      VectorXd cstar(P);
      for (int j = 0; j < P; ++j) cstar[j] = rng.Normal();
      const VectorXd y = A * cstar;
      const VectorXd ff = Af * cstar;
      for (const auto& [name, opt] : solvers) {
        std::string status = "ok";
        double ce = kNaN, re = kNaN, fe = kNaN;
        try {
          const hshfit::Solution sol = hshfit::SolveLeastSquares(A, y, VectorXd(), opt);
          const VectorXd ch = sol.coefficients.col(0);
          if (!ch.allFinite()) {
            status = "non-finite";
          } else {
            ce = (ch - cstar).norm() / cstar.norm();
            re = (A * ch - y).norm() / y.norm();
            fe = (Af * ch - ff).norm() / ff.norm();
          }
        } catch (const hsh::Error&) {
          status = "failed";
        }
        std::printf("%s,%d,%d,%ld,%s,%s,%s,%s,%s,%s,%s\n", k.name.c_str(), order, P,
                    static_cast<long>(x.size()), G(c.kappa).c_str(), G(c.kappa_normal).c_str(),
                    name.c_str(), status.c_str(), G(ce).c_str(), G(re).c_str(), G(fe).c_str());
      }
      std::fflush(stdout);
    }
  }
  EndSection();
}

// --------------------------------- (c) ridge vs smoothness, rank deficient

struct FreshSet {
  DirectionPairs x;
  VectorXd f;       // truth
  VectorXd all;     // mask: theta_i, theta_o <= 80 degrees
  VectorXd away;    // and theta_i >= 5 degrees from every measured incidence
  VectorXd near;    // and theta_i within 2 degrees of a measured incidence
};

FreshSet MakeFresh(const hshfit::AnalyticBrdf& brdf, const std::vector<double>& incidences, int count,
                   std::uint64_t seed) {
  FreshSet fs;
  fs.x = Uniform(count, seed);
  fs.f = brdf.Evaluate(fs.x);
  fs.all = Mask(fs.x, 80 * kDeg);
  fs.away = fs.all;
  fs.near = fs.all;
  for (Eigen::Index s = 0; s < fs.x.size(); ++s) {
    double d = kInf;
    for (double t : incidences) d = std::min(d, std::abs(fs.x.theta_i[s] - t));
    if (d < 5 * kDeg) fs.away[s] = 0;
    if (d > 2 * kDeg) fs.near[s] = 0;
  }
  return fs;
}

void RegularisationStudy(const Config& cfg) {
  const Family family = Family::kIsotropicHsh;
  const int order = cfg.quick ? 5 : 8;
  const auto basis = hsh::MakeBasis(family, order);
  const int P = basis->size();
  struct Design {
    std::string name;
    Sampling sampling;
    hshfit::SamplingOptions options;
    std::vector<double> incidences;
  };
  std::vector<Design> designs;
  {
    hshfit::SamplingOptions o;
    o.count = cfg.quick ? 1500 : 4000;
    o.seed = 21;
    designs.push_back({"few-incidence", Sampling::kFewIncidence, o, o.few_theta_i});
    hshfit::SamplingOptions p;
    p.n_theta_o = 90;
    designs.push_back({"inplane", Sampling::kInPlane, p, p.theta_i});
  }
  const std::vector<std::string> brdfs = cfg.quick ? std::vector<std::string>{"cook-torrance"}
                                                   : std::vector<std::string>{"cook-torrance", "oren-nayar"};
  const std::vector<double> rel = hshfit::LogSpace(1e-12, 1e3, cfg.quick ? 16 : 46);
  const double noise = 0.01;
  Meta("regularisation_family", hsh::ToString(family));
  Meta("regularisation_order", std::to_string(order));
  Meta("regularisation_P", std::to_string(P));
  Meta("regularisation_noise", G(noise));
  std::ostringstream path_rows, choice_rows;
  for (const Design& d : designs) {
    const DirectionPairs x = hshfit::Sample(d.sampling, d.options);
    const long S = static_cast<long>(x.size());
    const MatrixXd A = hshfit::BuildDesignMatrix(*basis, x);
    const Conditioning cond = Condition(A);
    Meta("regularisation_design_" + d.name,
         "S=" + std::to_string(S) + " rank=" + std::to_string(cond.rank) + " kappa=" + G(cond.kappa));
    for (const std::string& bname : brdfs) {
      const auto brdf = hshfit::MakeAnalyticBrdf(bname);
      VectorXd y = brdf->Evaluate(x);
      hshfit::AddRelativeNoise(&y, noise, 5);
      const FreshSet fs = MakeFresh(*brdf, d.incidences, cfg.quick ? 4000 : 20000, 77);
      const MatrixXd Af = hshfit::BuildDesignMatrix(*basis, fs.x);
      const MatrixXd Gm = hshfit::Gram(A);
      const MatrixXd B = A.transpose() * y;
      const VectorXd yy = VectorXd::Constant(1, y.squaredNorm());
      for (hshfit::Regulariser reg : {hshfit::Regulariser::kRidge, hshfit::Regulariser::kSmoothness}) {
        const VectorXd R = hshfit::PenaltyWeights(basis->index(), reg);
        const hshfit::RegularisationPath path(Gm, B, yy, R, S);
        const double base = path.scale() / double(S);  // lambda scale, as in Fit()
        for (double r : rel) {
          const double lambda = r * base;
          const VectorXd c = path.Solve(lambda * S).col(0);
          const VectorXd pred = Af * c;
          const VectorXd tr = A * c;
          path_rows << d.name << ',' << bname << ',' << hshfit::ToString(reg) << ',' << G(r) << ','
                    << G(lambda) << ',' << G(path.EffectiveDof(lambda * S)) << ','
                    << G(Nrmse(pred, fs.f, fs.all)) << ',' << G(Nrmse(pred, fs.f, fs.away)) << ','
                    << G(Nrmse(pred, fs.f, fs.near)) << ',' << G((tr - y).norm() / y.norm()) << '\n';
        }
        // The rules the fitter offers, through Fit() itself.
        struct Rule {
          std::string name;
          hshfit::LambdaRule rule;
          hshfit::FoldKind folds;
        };
        for (const Rule& rule : {Rule{"gcv", hshfit::LambdaRule::kGcv, hshfit::FoldKind::kRandom},
                                 Rule{"cv-random", hshfit::LambdaRule::kCv, hshfit::FoldKind::kRandom},
                                 Rule{"cv-incidence", hshfit::LambdaRule::kCv, hshfit::FoldKind::kIncidence}}) {
          hshfit::FitOptions o = PlainFitOptions(family, order);
          o.solver.solver = hshfit::Solver::kCod;
          o.regulariser = reg;
          o.lambda_rule = rule.rule;
          o.fold_kind = rule.folds;
          o.folds = 10;  // <= 10 incidence groups: leave-one-incidence-out
          const hshfit::FitReport rep = hshfit::Fit(MakeData(x, y), o);
          const VectorXd pred = hshfit::PredictBrdf(rep.model, fs.x).col(0);
          choice_rows << d.name << ',' << bname << ',' << hshfit::ToString(reg) << ',' << rule.name << ','
                      << G(rep.lambda) << ',' << G(rep.lambda / base) << ',' << G(rep.dof) << ','
                      << G(Nrmse(pred, fs.f, fs.all)) << ',' << G(Nrmse(pred, fs.f, fs.away)) << ','
                      << G(Nrmse(pred, fs.f, fs.near)) << '\n';
        }
      }
      // No penalty: the minimum-norm least-squares solution (cod).
      hshfit::FitOptions o = PlainFitOptions(family, order);
      o.solver.solver = hshfit::Solver::kCod;
      const hshfit::FitReport rep = hshfit::Fit(MakeData(x, y), o);
      const VectorXd pred = hshfit::PredictBrdf(rep.model, fs.x).col(0);
      choice_rows << d.name << ',' << bname << ",none,lambda=0 (cod)," << G(0) << ',' << G(0) << ','
                  << G(rep.dof) << ',' << G(Nrmse(pred, fs.f, fs.all)) << ','
                  << G(Nrmse(pred, fs.f, fs.away)) << ',' << G(Nrmse(pred, fs.f, fs.near)) << '\n';
    }
  }
  Section("regularisation_path",
          "design,brdf,regulariser,rel_lambda,lambda,dof,fresh_all,fresh_away,fresh_near,train_nrmse");
  std::printf("%s", path_rows.str().c_str());
  EndSection();
  Section("regularisation_choice",
          "design,brdf,regulariser,rule,lambda,rel_lambda,dof,fresh_all,fresh_away,fresh_near");
  std::printf("%s", choice_rows.str().c_str());
  EndSection();
}

// ------------------------------------------- (d) basis evaluation accuracy

using Mp50 = boost::multiprecision::cpp_bin_float_50;
using Mp100 = boost::multiprecision::cpp_bin_float_100;

// T_n^m(theta) for all 0 <= m <= n <= order in 50 digits, by the
// UNnormalised recurrence (a different algorithm from the library's
// normalised one) and factorial normalisation, exact in 50-digit arithmetic:
//   P_m^m = (2m-1)!! s^m,  P_{m+1}^m = (2m+1) x P_m^m,
//   (n-m) P_n^m = (2n-1) x P_{n-1}^m - (n+m-1) P_{n-2}^m,
//   T_n^m = sqrt((2n+1)(n-m)! / (2 pi (n+m)!)) P_n^m,
// x = 2 cos(theta) - 1, s = sqrt(1 - x^2) (no Condon-Shortley phase).
std::vector<Mp50> LegendreMp(int order, double theta) {
  const Mp50 t = theta;
  const Mp50 x = 2 * cos(t) - 1;
  const Mp50 s = sqrt(1 - x * x);
  const Mp50 pi = boost::math::constants::pi<Mp50>();
  std::vector<Mp50> fact(2 * order + 2);
  fact[0] = 1;
  for (int k = 1; k < static_cast<int>(fact.size()); ++k) fact[k] = fact[k - 1] * k;
  std::vector<Mp50> out(hsh::LegendreCount(order));
  Mp50 pmm = 1;  // (2m-1)!! s^m
  for (int m = 0; m <= order; ++m) {
    if (m > 0) pmm *= (2 * m - 1) * s;
    Mp50 p2 = 0, p1 = pmm;
    for (int n = m; n <= order; ++n) {
      Mp50 pn;
      if (n == m) pn = pmm;
      else if (n == m + 1) pn = (2 * m + 1) * x * pmm;
      else pn = ((2 * n - 1) * x * p1 - (n + m - 1) * p2) / (n - m);
      if (n > m) { p2 = p1; p1 = pn; }
      out[hsh::LegendreIndex(n, m)] = sqrt((2 * n + 1) * fact[n - m] / (2 * pi * fact[n + m])) * pn;
    }
  }
  return out;
}

// The explicit (factorial) formula in 50 digits, for the cross-check of
// LegendreMp at low degree: P_n^m = s^m d^m/dx^m 2^-n sum_k (-1)^k C(n,k) C(2n-2k,n) x^(n-2k).
Mp50 LegendreExplicitMp(int n, int m, double theta) {
  const Mp50 t = theta;
  const Mp50 x = 2 * cos(t) - 1;
  const Mp50 s = sqrt(1 - x * x);
  auto fact = [](int k) {
    Mp50 f = 1;
    for (int i = 2; i <= k; ++i) f *= i;
    return f;
  };
  Mp50 dm = 0;
  for (int k = 0; 2 * k <= n; ++k) {
    const int power = n - 2 * k;
    if (power < m) continue;
    const Mp50 c = ((k % 2) ? -1 : 1) * fact(2 * n - 2 * k) / (fact(k) * fact(n - k) * fact(n - 2 * k));
    dm += c * fact(power) / fact(power - m) * pow(x, power - m);
  }
  dm /= pow(Mp50(2), n);
  const Mp50 pi = boost::math::constants::pi<Mp50>();
  return sqrt((2 * n + 1) * fact(n - m) / (2 * pi * fact(n + m))) * pow(s, m) * dm;
}

// R_n^l(rho) by the factorial sum in 100 digits, at the exact double rho:
// sum_k (-1)^k (n-k)! / (k! ((n+l)/2-k)! ((n-l)/2-k)!) rho^(n-2k). Its
// cancellation (terms up to ~1e29 at n = 100) leaves > 65 correct digits.
Mp100 ZernikeMp(int n, int l, double rho) {
  auto fact = [](int k) {
    Mp100 f = 1;
    for (int i = 2; i <= k; ++i) f *= i;
    return f;
  };
  const Mp100 r = rho;
  Mp100 sum = 0;
  for (int k = 0; k <= (n - l) / 2; ++k) {
    const Mp100 c = ((k % 2) ? -1 : 1) * fact(n - k) / (fact(k) * fact((n + l) / 2 - k) * fact((n - l) / 2 - k));
    sum += c * pow(r, n - 2 * k);
  }
  return sum;
}

void BasisEvalStudy(const Config& cfg) {
  const int max_order = cfg.quick ? 30 : 100;
  // Polar angles: 40 midpoints of [0, pi/2] plus both ends (the pole and the
  // horizon, where s = 0 and x = +-1).
  std::vector<double> thetas = {0.0, kPi / 2};
  const int nt = cfg.quick ? 12 : 40;
  for (int k = 0; k < nt; ++k) thetas.push_back((k + 0.5) / nt * kPi / 2);
  Meta("basis_eval_thetas", std::to_string(thetas.size()));

  // Reference tables and the recurrence at every theta.
  const int L = hsh::LegendreCount(max_order);
  std::vector<std::vector<Mp50>> ref(thetas.size());
  std::vector<double> rec(L * thetas.size());
  for (size_t t = 0; t < thetas.size(); ++t) ref[t] = LegendreMp(max_order, thetas[t]);
  hsh::HemisphericalLegendreBatch(max_order, thetas.data(), static_cast<int>(thetas.size()), rec.data(),
                                  static_cast<int>(thetas.size()));
  // Cross-check of the two 50-digit references (n <= 30; the explicit sum
  // loses at most ~20 of the 50 digits there).
  double cross = 0;
  for (size_t t = 0; t < thetas.size(); t += 3)
    for (int n = 0; n <= std::min(30, max_order); n += 3)
      for (int m = 0; m <= n; m += 2) {
        const Mp50 e = abs(LegendreExplicitMp(n, m, thetas[t]) - ref[t][hsh::LegendreIndex(n, m)]);
        cross = std::max(cross, static_cast<double>(e));
      }
  Meta("basis_eval_legendre_reference_crosscheck", G(cross));

  // Per degree n: max over m and theta of the absolute error, and of the
  // error scaled by max_theta |T_n^m| (per m).
  Section("basis_eval", "function,method,n,max_abs_err,max_scaled_err,max_abs_value");
  for (int n = 0; n <= max_order; ++n) {
    double abs_rec = 0, abs_fac = 0, sc_rec = 0, sc_fac = 0, vmax = 0;
    for (int m = 0; m <= n; ++m) {
      const int k = hsh::LegendreIndex(n, m);
      double scale = 0, er = 0, ef = 0;
      for (size_t t = 0; t < thetas.size(); ++t) {
        const double r = static_cast<double>(ref[t][k]);
        scale = std::max(scale, std::abs(r));
        er = std::max(er, static_cast<double>(abs(Mp50(rec[k * thetas.size() + t]) - ref[t][k])));
        ef = std::max(ef, static_cast<double>(
                              abs(Mp50(hsh::HemisphericalLegendreReference(n, m, thetas[t])) - ref[t][k])));
      }
      vmax = std::max(vmax, scale);
      abs_rec = std::max(abs_rec, er);
      abs_fac = std::max(abs_fac, ef);
      if (scale > 0) {
        sc_rec = std::max(sc_rec, er / scale);
        sc_fac = std::max(sc_fac, ef / scale);
      }
    }
    std::printf("hsh-T,recurrence,%d,%s,%s,%s\n", n, G(abs_rec).c_str(), G(sc_rec).c_str(), G(vmax).c_str());
    std::printf("hsh-T,factorial,%d,%s,%s,%s\n", n, G(abs_fac).c_str(), G(sc_fac).c_str(), G(vmax).c_str());
  }
  std::fflush(stdout);
  // Zernike radial R_n^l at rho(theta) on the same grid; |R| <= 1 = R(1).
  for (int n = 0; n <= max_order; ++n) {
    double abs_rec = 0, abs_fac = 0, sc_rec = 0, sc_fac = 0;
    for (int l = n % 2; l <= n; l += 2) {
      double scale = 0, er = 0, ef = 0;
      for (double th : thetas) {
        const double rho = hsh::ZernikeRho(th);
        const Mp100 r = ZernikeMp(n, l, rho);
        scale = std::max(scale, std::abs(static_cast<double>(r)));
        er = std::max(er, static_cast<double>(abs(Mp100(hsh::ZernikeRadial(n, l, rho)) - r)));
        ef = std::max(ef, static_cast<double>(abs(Mp100(hsh::ZernikeRadialReference(n, l, rho)) - r)));
      }
      abs_rec = std::max(abs_rec, er);
      abs_fac = std::max(abs_fac, ef);
      if (scale > 0) {
        sc_rec = std::max(sc_rec, er / scale);
        sc_fac = std::max(sc_fac, ef / scale);
      }
    }
    std::printf("zernike-R,recurrence,%d,%s,%s,1\n", n, G(abs_rec).c_str(), G(sc_rec).c_str());
    std::printf("zernike-R,factorial,%d,%s,%s,1\n", n, G(abs_fac).c_str(), G(sc_fac).c_str());
  }
  EndSection();
}

// ------------------------------------------------------------ (e) outliers

void OutlierStudy(const Config& cfg) {
  struct Case {
    std::string brdf;
    int order;
  };
  const std::vector<Case> cases = cfg.quick ? std::vector<Case>{{"oren-nayar", 4}}
                                            : std::vector<Case>{{"oren-nayar", 6}, {"cook-torrance", 8}};
  const std::vector<double> fractions =
      cfg.quick ? std::vector<double>{0.0, 0.1} : std::vector<double>{0, 0.01, 0.02, 0.05, 0.1, 0.15, 0.2};
  const int S = cfg.quick ? 1000 : 3000;
  const double factor = 10, noise = 0.01;
  Meta("outliers_samples", std::to_string(S));
  Meta("outliers_factor", G(factor));
  Meta("outliers_noise", G(noise));
  Section("outliers", "brdf,family,order,P,fraction,method,fresh_nrmse,fresh_rel_rms");
  const Family family = Family::kIsotropicHsh;
  for (const Case& cs : cases) {
    const auto brdf = hshfit::MakeAnalyticBrdf(cs.brdf);
    const DirectionPairs x = Uniform(S, 31);
    const FreshSet fs = MakeFresh(*brdf, {}, cfg.quick ? 4000 : 20000, 78);
    const int P = hsh::BasisSize(family, cs.order);
    for (double frac : fractions) {
      VectorXd y = brdf->Evaluate(x);
      hshfit::AddRelativeNoise(&y, noise, 6);
      hshfit::AddOutliers(&y, frac, factor, 8);
      struct Method {
        std::string name;
        hshfit::Solver solver;
        hshfit::Loss loss;
      };
      for (const Method& m : {Method{"least-squares (qr)", hshfit::Solver::kQr, hshfit::Loss::kNone},
                              Method{"huber (ceres-dense-qr)", hshfit::Solver::kCeresDenseQr, hshfit::Loss::kHuber},
                              Method{"cauchy (ceres-dense-qr)", hshfit::Solver::kCeresDenseQr, hshfit::Loss::kCauchy}}) {
        hshfit::FitOptions o = PlainFitOptions(family, cs.order);
        o.solver.solver = m.solver;
        o.solver.loss = m.loss;
        const hshfit::FitReport rep = hshfit::Fit(MakeData(x, y), o);
        const VectorXd pred = hshfit::PredictBrdf(rep.model, fs.x).col(0);
        std::printf("%s,%s,%d,%d,%s,%s,%s,%s\n", cs.brdf.c_str(), hsh::ToString(family).c_str(), cs.order, P,
                    G(frac).c_str(), m.name.c_str(), G(Nrmse(pred, fs.f, fs.all)).c_str(),
                    G(RelRms(pred, fs.f, fs.all)).c_str());
        std::fflush(stdout);
      }
    }
  }
  EndSection();
}

// ------------------------------------------------------------- (f) grazing

void GrazingStudy(const Config& cfg) {
  struct FamilyOrder {
    Family family;
    int order;
  };
  const std::vector<FamilyOrder> fams =
      cfg.quick ? std::vector<FamilyOrder>{{Family::kIsotropicHsh, 4}, {Family::kZernikeIso, 4}}
                : std::vector<FamilyOrder>{{Family::kIsotropicHsh, 8},
                                           {Family::kZernikeIso, 10},
                                           {Family::kHelmholtzHsh, 3},
                                           {Family::kHalfDiffHsh, 8}};
  const std::vector<std::string> brdfs = cfg.quick ? std::vector<std::string>{"cook-torrance"}
                                                   : std::vector<std::string>{"cook-torrance", "oren-nayar"};
  const int S = cfg.quick ? 2000 : 10000;
  const double noise = 0.01;
  Meta("grazing_samples", std::to_string(S));
  Meta("grazing_noise", G(noise));
  const DirectionPairs x_all = Uniform(S, 41);
  // No grazing pair: theta_i and theta_o <= 70 degrees (a reciprocal basis
  // would otherwise learn grazing incidence from grazing outgoing pairs).
  const DirectionPairs x_ng = CappedUniform(S, 70 * kDeg, 42);
  const DirectionPairs fresh = Uniform(cfg.quick ? 6000 : 40000, 79);
  // Bins of theta_i after ordering each pair so that theta_i >= theta_o,
  // i.e. of max(theta_i, theta_o): a reciprocal model has f(a, b) = f(b, a),
  // so a pair with a grazing outgoing direction is a grazing-incidence pair.
  const std::vector<std::pair<double, double>> bins = {{0, 70}, {70, 80}, {80, 90}};
  Section("grazing", "brdf,family,order,P,training,lambda_rule,bin,n,rel_rms,median_rel,nrmse");
  for (const std::string& bname : brdfs) {
    const auto brdf = hshfit::MakeAnalyticBrdf(bname);
    const VectorXd f = brdf->Evaluate(fresh);
    for (const FamilyOrder& fo : fams) {
      for (const auto& [tname, xt] : {std::pair<std::string, const DirectionPairs*>{"all", &x_all},
                                      std::pair<std::string, const DirectionPairs*>{"no-grazing", &x_ng}}) {
        VectorXd y = brdf->Evaluate(*xt);
        hshfit::AddRelativeNoise(&y, noise, 9);
        for (const auto& [rname, rule] : {std::pair<std::string, hshfit::LambdaRule>{"none", hshfit::LambdaRule::kFixed},
                                          std::pair<std::string, hshfit::LambdaRule>{"smoothness-gcv", hshfit::LambdaRule::kGcv}}) {
          hshfit::FitOptions o = PlainFitOptions(fo.family, fo.order);
          o.solver.solver = hshfit::Solver::kQr;
          o.lambda_rule = rule;
          o.regulariser = hshfit::Regulariser::kSmoothness;
          const hshfit::FitReport rep = hshfit::Fit(MakeData(*xt, y), o);
          const VectorXd pred = hshfit::PredictBrdf(rep.model, fresh).col(0);
          for (const auto& [lo, hi] : bins) {
            VectorXd mask(fresh.size());
            for (Eigen::Index s = 0; s < fresh.size(); ++s) {
              const double t = std::max(fresh.theta_i[s], fresh.theta_o[s]);
              mask[s] = (t >= lo * kDeg && t < hi * kDeg + 1e-12) ? 1.0 : 0.0;
            }
            std::printf("%s,%s,%d,%d,%s,%s,%g-%g,%ld,%s,%s,%s\n", bname.c_str(), hsh::ToString(fo.family).c_str(),
                        fo.order, rep.model.n_coefficients(), tname.c_str(), rname.c_str(), lo, hi,
                        static_cast<long>(mask.sum()), G(RelRms(pred, f, mask)).c_str(),
                        G(MedianRel(pred, f, mask)).c_str(), G(Nrmse(pred, f, mask)).c_str());
          }
          std::fflush(stdout);
        }
      }
    }
  }
  EndSection();
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") {
      cfg.quick = true;
    } else if (a == "--only" && i + 1 < argc) {
      std::stringstream ss(argv[++i]);
      std::string item;
      while (std::getline(ss, item, ',')) cfg.only.insert(item);
    } else {
      std::fprintf(stderr, "usage: stability_study [--quick] [--only condition,accuracy,regularisation,"
                           "basis_eval,outliers,grazing]\n");
      return 2;
    }
  }
  try {
    Meta("mode", cfg.quick ? "quick" : "full");
    if (cfg.Runs("condition")) ConditionStudy(cfg);
    if (cfg.Runs("accuracy")) AccuracyStudy(cfg);
    if (cfg.Runs("regularisation")) RegularisationStudy(cfg);
    if (cfg.Runs("basis_eval")) BasisEvalStudy(cfg);
    if (cfg.Runs("outliers")) OutlierStudy(cfg);
    if (cfg.Runs("grazing")) GrazingStudy(cfg);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stability_study: %s\n", e.what());
    return 1;
  }
  return 0;
}
