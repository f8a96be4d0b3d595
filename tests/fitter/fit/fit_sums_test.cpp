// A fit in stages (fit.h: AccumulateFitSums, CombineFitSums, SolveFitSums,
// FinishFitReport) over two disjoint row ranges equals Fit of all rows, as
// a distributed fit (fitter/mpi) relies on; and the pieces it reads and
// combines with: row-range reads, error sums, coverage-based checks.
#include "hshfit/fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>

#include "fit_test_util.h"
#include "hsh/error.h"
#include "hshfit/measurement_file.h"
#include "hshfit/physical_checks.h"
#include "hshfit/sampling.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

// The stages change only the order of floating-point additions (two partial
// sums instead of one); coefficients and statistics then agree to a few
// ulps times cond(G) ~ 1e2 for the well-conditioned random designs below,
// far inside this bound (the target the MPI fit must meet, issue 8).
constexpr double kStagedRel = 1e-12;

double Rel(double a, double b) { return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-300}); }

// Known isotropic coefficients, 2 channels, 1 % noise, per-sample sigma.
Measurements NoisyData(Eigen::Index S) {
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 3);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(basis->size(), 2);
  for (Eigen::Index k = 0; k < c.rows(); ++k) c(k, 0) = c(k, 1) = 1.0 / (1 + k);
  c(0, 1) = 2;
  Measurements m = testing::FromCoefficients(*basis, testing::UniformPairs(S, 7), c);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.01);
  m.sigma = Eigen::MatrixXd::Constant(S, 1, 0.01);
  for (Eigen::Index k = 0; k < m.value.size(); ++k) m.value.data()[k] += n(rng);
  for (Eigen::Index s = 0; s < S; ++s) m.sigma(s, 0) = 0.01 * (1 + (s % 3));
  return m;
}

Measurements RowRange(const Measurements& m, Eigen::Index b, Eigen::Index e) {
  std::vector<Eigen::Index> rows(e - b);
  std::iota(rows.begin(), rows.end(), b);
  return m.Rows(rows);
}

void ExpectStagedEqualsFit(Solver solver, double lambda, LambdaRule rule) {
  const Measurements data = NoisyData(3000);
  FitOptions o;
  o.family = hsh::Family::kIsotropicHsh;
  o.order = 4;
  o.solver.solver = solver;
  o.lambda = lambda;
  o.lambda_rule = rule;
  o.physical_checks = false;  // compared separately below
  const FitReport whole = Fit(data, o);

  const Measurements a = RowRange(data, 0, 1234), b = RowRange(data, 1234, 3000);
  FitSums sums = AccumulateFitSums(a, o, FitSolver(o, data.size(), true));
  CombineFitSums(&sums, AccumulateFitSums(b, o, sums.solver));
  FitReport staged = SolveFitSums(sums, o, data.channels, true, [&](const Eigen::MatrixXd& c) {
    ResidualSums r = FitResiduals(a, o, c);
    r.Add(FitResiduals(b, o, c));
    return r;
  });
  FinishFitReport(&staged, o, nullptr, 0.0);

  const Eigen::MatrixXd& c0 = whole.model.coefficients;
  EXPECT_LE((staged.model.coefficients - c0).norm() / c0.norm(), kStagedRel) << ToString(solver);
  ASSERT_EQ(staged.channels.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    EXPECT_LE(Rel(staged.channels[c].train.rms, whole.channels[c].train.rms), kStagedRel);
    EXPECT_LE(Rel(staged.channels[c].train.rel_rms, whole.channels[c].train.rel_rms), kStagedRel);
    EXPECT_LE(Rel(staged.channels[c].train.max_rel, whole.channels[c].train.max_rel), kStagedRel);
    EXPECT_LE(Rel(staged.channels[c].sigma2, whole.channels[c].sigma2), kStagedRel);
  }
  EXPECT_EQ(staged.n_samples, 3000);
  EXPECT_LE(Rel(staged.lambda, whole.lambda), kStagedRel);
  EXPECT_LE(Rel(staged.dof, whole.dof), kStagedRel);
  EXPECT_LE(Rel(staged.condition, whole.condition), kStagedRel);
  EXPECT_LE(Rel(staged.residual_energy_fraction, whole.residual_energy_fraction), kStagedRel);
  // The non-reciprocal energy is a difference of two residual energies
  // (each ~1e-4 of ||y||^2 here) with an absolute accuracy ~1e-12 of
  // ||y||^2 (fit.cpp): compare it absolutely.
  EXPECT_NEAR(staged.nonreciprocal_energy_fraction, whole.nonreciprocal_energy_fraction, 1e-12);
  EXPECT_GT(whole.nonreciprocal_energy_fraction, 0);
  EXPECT_LE((staged.model.covariance - whole.model.covariance).norm() / whole.model.covariance.norm(), kStagedRel);
  EXPECT_EQ(staged.model.numbers.at("n_samples"), 3000);
  EXPECT_EQ(staged.model.strings.at("weighted"), "sigma");
}

TEST(FitSums, TwoRowRangesEqualOneFitLlt) {
  EXPECT_NO_FATAL_FAILURE(ExpectStagedEqualsFit(Solver::kLlt, 0.0, LambdaRule::kFixed));
}

TEST(FitSums, TwoRowRangesEqualOneFitTsqrWithLambda) {
  EXPECT_NO_FATAL_FAILURE(ExpectStagedEqualsFit(Solver::kTsqr, 1e-6, LambdaRule::kFixed));
}

TEST(FitSums, TwoRowRangesEqualOneFitGcv) {
  EXPECT_NO_FATAL_FAILURE(ExpectStagedEqualsFit(Solver::kLdlt, 0.0, LambdaRule::kGcv));
}

TEST(FitSums, RefusesWhatNeedsTheSamples) {
  FitOptions o;
  o.order = 2;
  o.solver.solver = Solver::kQr;
  EXPECT_THROW(FitSolver(o, 1000, true), hsh::Error);  // qr holds the design
  EXPECT_EQ(FitSolver(o, 1000, false), Solver::kQr);
  o.solver.solver = Solver::kLlt;
  o.lambda_rule = LambdaRule::kCv;
  const Measurements data = NoisyData(200);
  const FitSums sums = AccumulateFitSums(data, o, Solver::kLlt);
  EXPECT_THROW(SolveFitSums(sums, o, data.channels, true,
                            [&](const Eigen::MatrixXd& c) { return FitResiduals(data, o, c); }),
               hsh::Error);
}

TEST(FitSums, AutoStreamsNormalEquationsAndWarnsWhenItCannotSwitch) {
  FitOptions o;
  o.order = 4;
  o.physical_checks = false;
  EXPECT_EQ(FitSolver(o, 1000, true), Solver::kLlt);  // auto accumulates the Gram first
  // The holed grid at order 4: condition 6.4e5 (docs/STABILITY.md), where
  // the rule asks for tsqr; a fit from sums cannot re-read the samples.
  Measurements data;
  data.x = Sample(Sampling::kHoled, SamplingOptions{});
  data.value = Eigen::MatrixXd::Constant(data.x.size(), 1, 0.3);
  data.channels = {"value"};
  const FitSums sums = AccumulateFitSums(data, o, FitSolver(o, data.size(), true));
  const FitReport r = SolveFitSums(sums, o, data.channels, false,
                                   [&](const Eigen::MatrixXd& c) { return FitResiduals(data, o, c); });
  EXPECT_GT(r.condition, 1e4);
  EXPECT_EQ(r.model.solver, "llt");
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("auto solver"), std::string::npos) << r.warnings.front();
}

TEST(FitSums, ErrorSumsInPartsEqualMeasureErrors) {
  const Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(101, -0.5, 2.0), g = f + 0.1 * f.array().sin().matrix();
  const ErrorMeasures whole = MeasureErrors(g, f);
  ErrorSums parts;
  parts.Add(g.head(40), f.head(40));
  parts.Add(g.segment(40, 61), f.segment(40, 61));
  const ErrorMeasures p = parts.Measures();
  // Two partial sums instead of one: a few ulps.
  EXPECT_NEAR(p.rms, whole.rms, 1e-15);
  EXPECT_NEAR(p.nrmse, whole.nrmse, 1e-15);
  EXPECT_NEAR(p.rel_rms, whole.rel_rms, 1e-15);
  EXPECT_EQ(p.max_rel, whole.max_rel);  // a max is exact
  EXPECT_EQ(p.n, 101);
}

TEST(FitSums, CoverageChecksEqualChecksOfTheData) {
  const Measurements data = NoisyData(500);
  FitOptions o;
  o.order = 3;
  o.solver.solver = Solver::kLlt;
  o.physical_checks = false;
  const Model m = Fit(data, o).model;
  const PhysicalCheck a = CheckPhysics(m, data);
  EXPECT_EQ(CoverageStride(500), 1);
  EXPECT_EQ(CoverageStride(400001), 3);
  const PhysicalCheck b = CheckPhysics(m, data.x, data.BrdfValues().cwiseAbs().maxCoeff());
  EXPECT_EQ(a.far_fraction, b.far_fraction);  // the same computation on the same samples
  EXPECT_EQ(a.far_max_ratio, b.far_max_ratio);
  EXPECT_EQ(a.albedo_max, b.albedo_max);
  EXPECT_EQ(a.min_value, b.min_value);
}

TEST(FitSums, RowRangeReadEqualsTheRowsOfTheWholeFile) {
  testing::ScratchDir dir;
  const std::string path = dir / "m.h5";
  const Measurements m = testing::SmallMeasurements(100, 2, 2, 5);
  WriteMeasurements(path, m);
  EXPECT_EQ(CountMeasurements(path), 100);
  testing::ExpectSameMeasurements(ReadMeasurements(path, 30, 70), RowRange(m, 30, 70));
  testing::ExpectSameMeasurements(ReadMeasurements(path, 0, 100), m);
  testing::ExpectError([&] { ReadMeasurements(path, 90, 101); }, {path, "rows [90, 101)"});
  testing::ExpectError([&] { ReadMeasurements(path, 5, 5); }, {path, "rows [5, 5)"});
}

TEST(FitSums, ValidateCountsRowsFromTheFirstRowOfTheRange) {
  Measurements m = testing::SmallMeasurements(10, 1, 0, 2);
  m.value(4, 0) = std::numeric_limits<double>::quiet_NaN();
  // Row 4 of the range that starts at file row 1000 is file row 1004.
  EXPECT_NO_FATAL_FAILURE(testing::ExpectError([&] { m.Validate("f.h5", 1000); }, {"f.h5", "row 1004"}));
}

}  // namespace
}  // namespace hshfit
