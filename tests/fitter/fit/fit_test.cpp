// The whole fit: exact recoveries, multi-channel equivalence, weighting and
// covariance calibration, rank deficiency handled, accuracy on Cook-Torrance
// guarded at the documented values.
#include "hshfit/fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "fit_test_util.h"
#include "io_test_util.h"
#include "hsh/error.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/corruption.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/sampling.h"

namespace hshfit {
namespace {

// nrmse of isotropic HSH orders 2, 4, 8 on Cook-Torrance (see the last test).
constexpr double kCtNrmseAll[3] = {0.9900, 0.9874, 0.9813};
constexpr double kCtNrmse80[3] = {0.2860, 0.2676, 0.2030};

Measurements Synthetic(const AnalyticBrdf& brdf, const hsh::DirectionPairs& x, double noise, std::uint64_t seed) {
  Measurements m;
  m.x = x;
  m.value = brdf.Evaluate(x);
  m.channels = {"value"};
  if (noise > 0) AddRelativeNoise(&m, noise, seed);
  return m;
}

FitOptions Options(hsh::Family f, int order, Solver s = Solver::kQr) {
  FitOptions o;
  o.family = f;
  o.order = order;
  o.solver.solver = s;
  o.physical_checks = false;
  o.nonreciprocal_check = false;
  return o;
}

TEST(Fit, OrenNayarSigmaZeroIsOneCoefficientAtOrderZero) {
  const auto on = MakeAnalyticBrdf("oren-nayar", {{"sigma", 0.0}, {"rho", 0.8}});
  const Measurements m = Synthetic(*on, testing::UniformPairs(500, 1), 0, 0);
  const FitReport r = Fit(m, Options(hsh::Family::kIsotropicHsh, 0));
  ASSERT_EQ(r.model.n_coefficients(), 1);
  // f = rho / pi = c B_000 with B_000 = T_0^0(t_i) T_0^0(t_o) = 1 / (2 pi): c = 2 rho.
  EXPECT_NEAR(r.model.coefficients(0, 0), 2 * 0.8, 1e-14);
  EXPECT_LT(r.channels[0].train.rel_rms, 1e-14);  // exact up to rounding
}

TEST(Fit, LambertWithCosCosTargetIsExactAtOrderOne) {
  // f cos t_i cos t_o is in the order-1 span (cos t = (x + 1) / 2); eval
  // must give back f, not the fitted quantity.
  const auto on = MakeAnalyticBrdf("oren-nayar", {{"sigma", 0.0}, {"rho", 0.5}});
  const Measurements m = Synthetic(*on, testing::UniformPairs(400, 2), 0, 0);
  FitOptions o = Options(hsh::Family::kIsotropicHsh, 1);
  o.target = Target::kBrdfCosCos;
  const FitReport r = Fit(m, o);
  const auto fresh = testing::UniformPairs(300, 3);
  const Eigen::MatrixXd f = PredictBrdf(r.model, fresh);
  // Division by cos t_i cos t_o >= ~1e-3 here amplifies rounding to ~1e-12.
  EXPECT_LT((f.array() - 0.5 / hsh::kPi).abs().maxCoeff(), 1e-10);
}

TEST(Fit, RecoversKnownCoefficientsThroughThePipeline) {
  for (hsh::Family fam : hsh::AllFamilies()) {
    // halfdiff-hsh is not orthonormal on Omega x Omega: its design condition
    // at 3000 uniform samples is 32 at order 2 but 2.7e3 at order 4, where
    // the normal equations (llt, error ~ cond^2 eps) miss 1e-10.
    const int order = hsh::IsIsotropic(fam) && fam != hsh::Family::kHalfDiffHsh ? 4 : 2;
    const auto basis = hsh::MakeBasis(fam, order);
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(basis->size(), 1);
    for (int j = 0; j < basis->size(); ++j) c(j, 0) = std::sin(1.0 + j);
    const Measurements m = testing::FromCoefficients(*basis, testing::UniformPairs(3000, 4), c);
    for (Solver s : {Solver::kQr, Solver::kLlt, Solver::kSvd}) {
      const FitReport r = Fit(m, Options(fam, order, s));
      // Exact data, condition < 3 (halfdiff-hsh: 32) at 3000 uniform samples: 1e-10.
      EXPECT_LT((r.model.coefficients - c).cwiseAbs().maxCoeff(), 1e-10) << ToString(fam) << " " << ToString(s);
      EXPECT_EQ(r.rank, basis->size());
    }
  }
}

TEST(Fit, ColumnSubsetFitsOnlyThoseFunctions) {
  // Data made of every other function of isotropic-hsh order 4: a fit of
  // exactly those columns (listed out of order) recovers them, keeps them in
  // basis order, and streams (llt) and holds (qr) alike.
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 4);
  std::vector<hsh::BasisIndex> keep;
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(basis->size(), 1);
  for (int j = 0; j < basis->size(); j += 2) {
    keep.insert(keep.begin(), basis->index()[j]);  // reversed
    c(j, 0) = std::cos(1.0 + j);
  }
  const Measurements m = testing::FromCoefficients(*basis, testing::UniformPairs(2000, 5), c);
  for (Solver s : {Solver::kQr, Solver::kLlt}) {
    FitOptions o = Options(hsh::Family::kIsotropicHsh, 4, s);
    o.columns = keep;
    const FitReport r = Fit(m, o);
    ASSERT_EQ(r.model.n_coefficients(), static_cast<int>(keep.size()));
    for (int k = 0; k < r.model.n_coefficients(); ++k) {
      EXPECT_EQ(r.model.index[k], basis->index()[2 * k]);
      // Exact in-span data, condition < 3 at 2000 uniform pairs.
      EXPECT_NEAR(r.model.coefficients(k, 0), c(2 * k, 0), 1e-10) << ToString(s);
    }
    EXPECT_EQ(r.model.numbers.at("pruned_from"), basis->size());
    EXPECT_LT(r.channels[0].train.rms, 1e-12);
  }
}

TEST(Fit, MultiChannelEqualsPerChannel) {
  const auto ct = MakeAnalyticBrdf("cook-torrance");
  const auto on = MakeAnalyticBrdf("oren-nayar");
  const auto x = testing::UniformPairs(2000, 5);
  Measurements m;
  m.x = x;
  m.value.resize(x.size(), 2);
  m.value.col(0) = ct->Evaluate(x);
  m.value.col(1) = on->Evaluate(x);
  m.channels = {"ct", "on"};
  const FitOptions o = Options(hsh::Family::kIsotropicHsh, 5);
  const FitReport both = Fit(m, o);
  for (int c = 0; c < 2; ++c) {
    const FitReport one = Fit(m.Channel(c), o);
    // One factorisation with two right-hand sides vs one each: identical up to rounding.
    EXPECT_LT((both.model.coefficients.col(c) - one.model.coefficients.col(0)).norm() /
                  one.model.coefficients.norm(), 1e-12);
  }
}

TEST(Fit, KnownSigmasGiveUnitReducedChiSquareAndCalibratedCovariance) {
  // Order 2 isotropic (10 functions), 400 samples, Gaussian noise of known
  // per-sample sigma: over 300 noise draws the empirical coefficient
  // covariance must match the reported one.
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 2);
  const auto x = testing::UniformPairs(400, 6);
  Eigen::MatrixXd c0(basis->size(), 1);
  for (int j = 0; j < basis->size(); ++j) c0(j, 0) = 1.0 / (1 + j);
  Measurements clean = testing::FromCoefficients(*basis, x, c0);
  clean.sigma = Eigen::VectorXd::LinSpaced(x.size(), 0.01, 0.05);
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g(0, 1);
  const int draws = 300;
  Eigen::MatrixXd coef(basis->size(), draws);
  double chi2 = 0;
  Eigen::MatrixXd reported;
  for (int d = 0; d < draws; ++d) {
    Measurements m = clean;
    for (Eigen::Index s = 0; s < x.size(); ++s) m.value(s, 0) += clean.sigma(s, 0) * g(rng);
    const FitReport r = Fit(m, Options(hsh::Family::kIsotropicHsh, 2));
    coef.col(d) = r.model.coefficients.col(0);
    chi2 += r.channels[0].sigma2 / draws;
    reported = r.model.covariance * r.model.sigma2[0];
  }
  // Mean reduced chi-square over 300 draws of 390 degrees of freedom:
  // sd = sqrt(2/390)/sqrt(300) = 0.004; 0.02 is five sd.
  EXPECT_NEAR(chi2, 1.0, 0.02);
  const Eigen::MatrixXd centred = coef.colwise() - coef.rowwise().mean();
  const Eigen::MatrixXd empirical = centred * centred.transpose() / (draws - 1);
  // Variance estimates from 300 draws have relative sd sqrt(2/299) = 0.08;
  // 0.3 allows ~4 sd on the worst of 10 diagonal entries.
  for (int j = 0; j < basis->size(); ++j)
    EXPECT_NEAR(empirical(j, j) / reported(j, j), 1.0, 0.3) << "coefficient " << j;
}

TEST(Fit, RankDeficientDesignIsReportedAndRegularisationStaysBounded) {
  // Three incidences and order 8: the polar dependence on theta_i cannot be
  // determined (at most 3 independent values per outgoing direction).
  const auto ct = MakeAnalyticBrdf("cook-torrance");
  SamplingOptions so;
  so.count = 6000;
  so.seed = 3;
  const Measurements m = Synthetic(*ct, Sample(Sampling::kFewIncidence, so), 0.01, 4);
  FitOptions plain = Options(hsh::Family::kIsotropicHsh, 8, Solver::kCod);
  const FitReport r = Fit(m, plain);
  EXPECT_LT(r.rank, r.model.n_coefficients());
  EXPECT_GT(r.condition, 1e6);
  bool warned = false;
  for (const auto& w : r.warnings) warned |= w.find("rank deficient") != std::string::npos;
  EXPECT_TRUE(warned);

  // Away from the measured incidences (theta_i = 45 and 75 degrees), outgoing
  // theta_o <= 60 degrees where the truth is moderate.
  hsh::DirectionPairs away(2 * 30 * 12);
  Eigen::Index k = 0;
  for (double ti : {hsh::kPi / 4, 5 * hsh::kPi / 12})
    for (int a = 0; a < 30; ++a)
      for (int b = 0; b < 12; ++b) away.set(k++, {ti, 0.0}, {hsh::kPi / 3 * a / 29, 2 * hsh::kPi * b / 12});
  const Eigen::VectorXd truth = ct->Evaluate(away);
  FitOptions reg = plain;
  reg.solver.solver = Solver::kQr;
  reg.regulariser = Regulariser::kSmoothness;
  reg.lambda_rule = LambdaRule::kGcv;
  const FitReport rr = Fit(m, reg);
  const double err_reg = (PredictBrdf(rr.model, away).col(0) - truth).norm() / truth.norm();
  const double err_plain = (PredictBrdf(r.model, away).col(0) - truth).norm() / truth.norm();
  // The regularised model interpolates smoothly between incidences (error of
  // the order of the model's own truncation, measured 0.1-0.2); the
  // minimum-norm unregularised one is free in the undetermined directions.
  EXPECT_LT(err_reg, 0.5);
  EXPECT_LT(err_reg, err_plain);
  EXPECT_GT(rr.lambda, 0.0);
}

TEST(Fit, RankDeficientNormalEquationsAreRefusedByLltAndReportedByLdlt) {
  // Three incidences at order 8: exactly rank deficient (as above), so the
  // Cholesky pivots of the undetermined directions are rounding noise,
  // whatever the kernel, far below the rank threshold (normal_matrix.h).
  const auto ct = MakeAnalyticBrdf("cook-torrance");
  SamplingOptions so;
  so.count = 6000;
  so.seed = 3;
  const Measurements m = Synthetic(*ct, Sample(Sampling::kFewIncidence, so), 0.01, 4);
  testing::ExpectError([&] { Fit(m, Options(hsh::Family::kIsotropicHsh, 8, Solver::kLlt)); },
                       {"solver llt", "rank deficient", "lambda", "cod or svd"}, "llt");
  const FitReport r = Fit(m, Options(hsh::Family::kIsotropicHsh, 8, Solver::kLdlt));
  const int P = r.model.n_coefficients();
  EXPECT_GT(r.solver_rank, 0);
  EXPECT_LT(r.solver_rank, P);
  bool said = false;
  for (const auto& w : r.warnings) said |= w.find("minimum-norm") != std::string::npos;
  EXPECT_TRUE(said) << "ldlt's fallback is not in the report's warnings";
  EXPECT_NE(r.model.strings.at("warnings").find("minimum-norm"), std::string::npos);  // and in the model file
  EXPECT_EQ(r.model.numbers.at("solver_rank"), r.solver_rank);
  EXPECT_TRUE(r.model.coefficients.allFinite());
}

TEST(Fit, ValidatesItsMeasurementsNamingTheRow) {
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 2);
  const Measurements good =
      testing::FromCoefficients(*basis, testing::UniformPairs(200, 9), Eigen::VectorXd::Ones(basis->size()));
  const FitOptions o = Options(hsh::Family::kIsotropicHsh, 2);
  ASSERT_NO_THROW(Fit(good, o));
  Measurements m = good;
  m.value(7, 0) = std::numeric_limits<double>::quiet_NaN();
  testing::ExpectError([&] { Fit(m, o); }, {"Fit: measurements", "row 7", "not finite"}, "nan value");
  m = good;
  m.x.theta_o[3] = 2.0;  // radians, beyond pi/2
  testing::ExpectError([&] { Fit(m, o); }, {"Fit: measurements", "row 3", "theta_o", "[0, pi/2]"}, "theta range");
  m = good;
  m.x.phi_i[5] = std::numeric_limits<double>::infinity();
  testing::ExpectError([&] { Fit(m, o); }, {"row 5", "phi_i is not finite"}, "phi");
  m = good;
  m.value.conservativeResize(150, 1);
  testing::ExpectError([&] { Fit(m, o); }, {"Fit: measurements", "150 rows", "200 direction pairs"}, "rows");
  m = good;
  m.channels.clear();
  testing::ExpectError([&] { Fit(m, o); }, {"0 channel names for 1 value columns"}, "channels");
  m = good;
  m.sigma = Eigen::MatrixXd::Constant(200, 1, -1.0);
  testing::ExpectError([&] { Fit(m, o); }, {"sigma must be finite and > 0"}, "sigma");
  m = good;
  m.x.resize(0);
  m.value.resize(0, 1);
  testing::ExpectError([&] { Fit(m, o); }, {"Fit: measurements: no samples"}, "empty");
}

// Documented in docs/FITTER.md: Cook-Torrance (paper's skin means), 1 %
// noise, 20 000 uniform samples, isotropic HSH, nrmse on 20 000 fresh
// noise-free samples, over all of Omega x Omega and over theta_i, theta_o <
// 80 degrees. The seeds are fixed, so the numbers are deterministic; the
// guards are the measured values plus 5 % (room for rounding differences
// across compilers, not for regressions). The all-domain nrmse is dominated
// by the few samples nearest grazing (CONVENTIONS 5: the BRDF is not square
// integrable) and varies from 0.92 to 0.99 across seeds; the theta < 80
// degree number is the informative one.
// --- The default solver (auto): ChooseSolver's rule in fit.cpp ---

constexpr double kEps = 2.220446049250313e-16;

double RelativeDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

TEST(Fit, DefaultSolverIsAutoAndRunsNormalEquationsWhenWellConditioned) {
  EXPECT_EQ(FitOptions().solver.solver, Solver::kAuto);
  // Noisy Cook-Torrance (a non-zero residual), isotropic-hsh order 6 on
  // 3000 uniform pairs (uniform designs stay below condition 5e2,
  // docs/STABILITY.md).
  const auto ct = MakeAnalyticBrdf("cook-torrance", {});
  const Measurements m = Synthetic(*ct, testing::UniformPairs(3000, 21), 0.01, 22);
  const FitReport def = Fit(m, Options(hsh::Family::kIsotropicHsh, 6, Solver::kAuto));
  const FitReport qr = Fit(m, Options(hsh::Family::kIsotropicHsh, 6, Solver::kQr));
  EXPECT_EQ(def.model.solver, "llt");
  EXPECT_NE(def.solver_reason.find("auto: condition"), std::string::npos) << def.solver_reason;
  EXPECT_EQ(def.model.strings.at("solver_reason"), def.solver_reason);
  ASSERT_LE(def.condition, 1e4);
  // Cholesky of the normal equations: forward error <= ~P eps kappa^2
  // (Higham, ch. 20, kappa^2 = cond(A^T A)); QR's own error is a smaller
  // eps kappa (+ the same kappa^2 residual term): the difference is bounded
  // by the normal equations' bound.
  const double P = def.model.n_coefficients();
  EXPECT_LT(RelativeDifference(def.model.coefficients, qr.model.coefficients), P * kEps * std::pow(def.condition, 2))
      << "condition " << def.condition;
  // The residual is stationary at the solution: its change is quadratic in
  // the coefficient change (bounded above by (P eps kappa^2)^2 <= 1e-20), so
  // what is left is rounding of the nrmse sums: 1e-12.
  EXPECT_NEAR(def.channels[0].train.nrmse, qr.channels[0].train.nrmse, 1e-12);
  EXPECT_EQ(def.status, FitStatus::kOk) << def.message;  // choosing llt is not a warning
}

TEST(Fit, DefaultSolverSwitchesToTsqrWhenIllConditioned) {
  // The holed grid (theta <= 60 deg, beam hole) at isotropic-hsh order 4:
  // condition 6.4e5 (docs/STABILITY.md), between 1e4 and 1e7.
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 4);
  Eigen::MatrixXd c(basis->size(), 1);
  for (int j = 0; j < basis->size(); ++j) c(j, 0) = std::cos(0.5 + j);
  const Measurements m = testing::FromCoefficients(*basis, Sample(Sampling::kHoled, SamplingOptions{}), c);
  const FitReport def = Fit(m, Options(hsh::Family::kIsotropicHsh, 4, Solver::kAuto));
  const FitReport qr = Fit(m, Options(hsh::Family::kIsotropicHsh, 4, Solver::kQr));
  ASSERT_GT(def.condition, 1e4);
  ASSERT_LT(def.condition, 1e7);
  EXPECT_EQ(def.model.solver, "tsqr");
  EXPECT_NE(def.solver_reason.find("tsqr"), std::string::npos) << def.solver_reason;
  // Exact in-span data (zero residual): both Householder QRs are backward
  // stable with forward error <= ~P eps kappa (Higham, ch. 19).
  const double P = basis->size();
  EXPECT_LT(RelativeDifference(def.model.coefficients, qr.model.coefficients), P * kEps * def.condition);
  EXPECT_LT(RelativeDifference(def.model.coefficients, c), P * kEps * def.condition);
}

TEST(Fit, DefaultSolverRefusesFewerSamplesThanCoefficientsWithoutAPenalty) {
  // 20 samples for 35 coefficients: no solver determines the model; the
  // default says so, and an explicit cod still gives the minimum-norm fit.
  const auto on = MakeAnalyticBrdf("oren-nayar", {{"sigma", 0.3}, {"rho", 0.5}});
  const Measurements m = Synthetic(*on, testing::UniformPairs(20, 41), 0, 0);
  FitOptions o = Options(hsh::Family::kIsotropicHsh, 4, Solver::kAuto);
  try {
    (void)Fit(m, o);
    ADD_FAILURE() << "auto fitted 20 samples with 35 coefficients";
  } catch (const hsh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("20 samples for 35 coefficients"), std::string::npos) << e.what();
  }
  o.lambda = 1e-6;  // a penalty determines it: fitted
  EXPECT_EQ(Fit(m, o).model.n_coefficients(), 35);
  o.lambda = 0;
  o.solver.solver = Solver::kCod;
  const FitReport cod = Fit(m, o);
  EXPECT_LE(cod.solver_rank, 20);
  EXPECT_EQ(cod.status, FitStatus::kWarnings);
}

TEST(Fit, DefaultSolverSwitchesToCodWhenRankDeficient) {
  // The in-plane grid (phi_o in {0, pi}) cannot separate cos(m dphi) for
  // different m: isotropic-hsh order 4 has rank 25 of 35 there.
  const auto on = MakeAnalyticBrdf("oren-nayar", {{"sigma", 0.3}, {"rho", 0.6}});
  const Measurements m = Synthetic(*on, Sample(Sampling::kInPlane, SamplingOptions{}), 0, 0);
  const FitReport def = Fit(m, Options(hsh::Family::kIsotropicHsh, 4, Solver::kAuto));
  const FitReport cod = Fit(m, Options(hsh::Family::kIsotropicHsh, 4, Solver::kCod));
  EXPECT_LT(def.rank, 35);
  EXPECT_EQ(def.model.solver, "cod");
  EXPECT_NE(def.solver_reason.find("rank deficient"), std::string::npos) << def.solver_reason;
  EXPECT_EQ(def.solver_rank, cod.solver_rank);  // cod of R and of A see the same singular values
  EXPECT_EQ(def.status, FitStatus::kWarnings);  // never silently: the rank-deficiency warning
  // Both are the minimum-norm least-squares solution with the same rank
  // threshold (rcond), from backward-stable factorisations of A and of its R
  // factor: they differ by rounding amplified by the condition of the kept
  // part (not reported); 1e-9 allows a kept-part condition up to ~1e5
  // (P eps kappa_kept = 35 * 2.2e-16 * 1e5 ~ 8e-10).
  EXPECT_LT(RelativeDifference(def.model.coefficients, cod.model.coefficients), 1e-9);
}

TEST(Fit, CookTorranceAccuracyByOrderMatchesTheDocs) {
  const auto ct = MakeAnalyticBrdf("cook-torrance");
  SamplingOptions tr, te;
  tr.count = te.count = 20000;
  tr.seed = 1;
  te.seed = 2;
  const Measurements m = Synthetic(*ct, Sample(Sampling::kUniform, tr), 0.01, 11);
  const hsh::DirectionPairs fresh = Sample(Sampling::kUniform, te);
  const Eigen::VectorXd truth = ct->Evaluate(fresh);
  std::vector<Eigen::Index> inner;
  for (Eigen::Index s = 0; s < fresh.size(); ++s)
    if (fresh.theta_i[s] < 80 * hsh::kPi / 180 && fresh.theta_o[s] < 80 * hsh::kPi / 180) inner.push_back(s);
  struct Row {
    int order;
    double nrmse_all, nrmse_80;
  };
  // Measured with this test's seeds (see docs/FITTER.md).
  const Row rows[] = {{2, kCtNrmseAll[0], kCtNrmse80[0]}, {4, kCtNrmseAll[1], kCtNrmse80[1]}, {8, kCtNrmseAll[2], kCtNrmse80[2]}};
  for (const Row& row : rows) {
    const FitReport r = Fit(m, Options(hsh::Family::kIsotropicHsh, row.order));
    const Eigen::VectorXd f = PredictBrdf(r.model, fresh).col(0);
    const double all = (f - truth).norm() / truth.norm();
    double num = 0, den = 0;
    for (Eigen::Index s : inner) {
      num += (f[s] - truth[s]) * (f[s] - truth[s]);
      den += truth[s] * truth[s];
    }
    const double in80 = std::sqrt(num / den);
    std::printf("order %d: nrmse all %.4f, theta < 80 deg %.4f\n", row.order, all, in80);
    EXPECT_LT(all, row.nrmse_all * 1.05) << "order " << row.order;
    EXPECT_LT(in80, row.nrmse_80 * 1.05) << "order " << row.order;
  }
}

}  // namespace
}  // namespace hshfit
