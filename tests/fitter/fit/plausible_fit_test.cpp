// The plausible fit (FitOptions::plausible, plausible_fit.h): checked on an
// independent dense set of direction pairs (grazing included) and by an
// independent albedo quadrature, against the unconstrained fit of the same
// data (which must violate, or the test could not fail).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <map>
#include <random>

#include "fit_test_util.h"
#include "hsh/angles.h"
#include "hsh/quadrature.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/fit.h"
#include "hshfit/design_matrix.h"
#include "hshfit/model_evaluation.h"
#include "internal/parallel_for.h"
#include "internal/plausible_fit.h"

namespace hshfit {
namespace {

// Independent of the constraint set: 1e5 random pairs, theta uniform in
// [0, 90) degrees (11 % within 10 degrees of the horizon) plus 2e4 more
// with both directions within 10 degrees of it; azimuths uniform.
hsh::DirectionPairs IndependentPairs(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> t(0.0, 90.0 * hsh::kDegree), g(80.0 * hsh::kDegree, 90.0 * hsh::kDegree),
      p(0.0, 2 * hsh::kPi);
  const Eigen::Index n = 100000, n_grazing = 20000;
  hsh::DirectionPairs x(n + n_grazing);
  for (Eigen::Index s = 0; s < n; ++s) x.set(s, {t(rng), p(rng)}, {t(rng), p(rng)});
  for (Eigen::Index s = n; s < n + n_grazing; ++s) x.set(s, {g(rng), p(rng)}, {g(rng), p(rng)});
  return x;
}

// The directional albedo at theta_i (phi_i = 0; channel 0) by a rule
// independent of the fit's: 40 Gauss-Legendre nodes in cos theta_o times
// 1536 equal azimuth steps (midpoints). Where both directions graze and face
// each other a half/difference model turns within a fraction of a degree of
// azimuth; this rule is within ~2e-4 of a 4096-step one there (measured on
// a sharp-lobe model, plausibility_set.cpp).
double AlbedoAt(const Model& m, double theta_i) {
  std::vector<double> mu, wmu;
  hsh::GaussLegendre(40, 0.0, 1.0, &mu, &wmu);
  const int n_phi = 1536;
  hsh::DirectionPairs x(static_cast<Eigen::Index>(mu.size()) * n_phi);
  Eigen::VectorXd w(x.size());
  Eigen::Index k = 0;
  for (size_t t = 0; t < mu.size(); ++t)
    for (int p = 0; p < n_phi; ++p, ++k) {
      x.set(k, {theta_i, 0.0}, {std::acos(mu[t]), 2 * hsh::kPi * (p + 0.5) / n_phi});
      w[k] = wmu[t] * mu[t] * 2 * hsh::kPi / n_phi;
    }
  return w.dot(PredictBrdf(m, x).col(0));
}

// Largest albedo at 60 incidences, theta_i up to 89.5 degrees (not the
// fit's 46 up to 89).
double AlbedoMax(const Model& m) {
  double best = -1e300;
  for (int t = 0; t < 60; ++t) best = std::max(best, AlbedoAt(m, 89.5 * hsh::kDegree * t / 59));
  return best;
}

// Cook-Torrance samples with 1 % relative noise, uniform in solid angle.
Measurements CookTorrance(double rho_s, double m, Eigen::Index n, std::uint64_t seed) {
  const auto brdf = MakeAnalyticBrdf(BrdfModel::kCookTorrance, {{"rho_s", rho_s}, {"m", m}});
  Measurements d;
  d.x = testing::UniformPairs(n, seed);
  d.value = brdf->Evaluate(d.x);
  std::mt19937_64 rng(seed + 1);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (Eigen::Index s = 0; s < n; ++s) d.value(s, 0) *= 1 + noise(rng);
  d.channels = {"value"};
  return d;
}

struct Extremes {
  double min = 0, max = 0;
};
Extremes OnIndependentPairs(const Model& m) {
  static const hsh::DirectionPairs x = IndependentPairs(99);
  const Eigen::MatrixXd f = PredictBrdf(m, x);
  return {f.minCoeff(), f.maxCoeff()};
}

// (isotropic-hsh order 8 brdf-coscos is not among them: there min f reaches
// -2.2e-4 of max f on these pairs, at the horizon, where g = f cos cos dips
// that the fit's 1e-6 dip tolerance admits are divided by cos theta -> 0;
// docs/FITTER.md, "Plausible fits", says so.)
class PlausibleFitOf : public ::testing::TestWithParam<std::tuple<hsh::Family, int, Target>> {};

TEST_P(PlausibleFitOf, ASharpLobeIsNonNegativeAndPassiveOffTheConstraintSet) {
  const auto [family, order, target] = GetParam();
  const Measurements data = CookTorrance(0.458, 0.125, 6000, 3);
  FitOptions o;
  o.family = family;
  o.order = order;
  o.target = target;
  o.regulariser = Regulariser::kSmoothness;
  o.lambda = 1e-6;
  o.nonreciprocal_check = false;
  const FitReport free = Fit(data, o);
  o.plausible = true;
  const FitReport plausible = Fit(data, o);
  const Extremes ef = OnIndependentPairs(free.model), ep = OnIndependentPairs(plausible.model);
  // The unconstrained fit of a sharp lobe goes negative (else this test
  // could not fail) ...
  ASSERT_LT(ef.min, -1e-2 * ef.max);
  EXPECT_TRUE(plausible.plausible.applied);
  EXPECT_GT(plausible.plausible.active_nonnegative, 0);
  // ... the constrained one stays above -1e-4 of its maximum on pairs it
  // never saw (issue 16's target), and passive at incidences it never saw.
  // Off the constraint set a polynomial can dip only between the set's
  // nodes (~3 degrees apart): second order in that spacing.
  EXPECT_GE(ep.min, -1e-4 * ep.max);
  // 1e-3: the fit's rule and this one are each within ~3e-4 of a fine rule.
  EXPECT_LE(AlbedoMax(plausible.model), 1.001);
  // The constraints cost training error (the unconstrained fit is the
  // least-squares minimum), and reported what they cost.
  EXPECT_GE(plausible.residual_energy_fraction, free.residual_energy_fraction);
  // The reported increase is J(c) - J(c_u) over ||W y||^2, here with the
  // penalty small: close to the residual-energy difference (to the penalty's share).
  EXPECT_NEAR(plausible.plausible.objective_increase,
              plausible.residual_energy_fraction - free.residual_energy_fraction,
              0.05 * plausible.plausible.objective_increase + 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Families, PlausibleFitOf,
                         ::testing::Values(std::make_tuple(hsh::Family::kIsotropicHsh, 8, Target::kBrdf),
                                           std::make_tuple(hsh::Family::kHalfDiffHsh, 6, Target::kBrdf),
                                           std::make_tuple(hsh::Family::kHalfDiffHsh, 6, Target::kBrdfCosCos),
                                           std::make_tuple(hsh::Family::kHalfDiffHsh, 6, Target::kBrdfCosCosSoft),
                                           std::make_tuple(hsh::Family::kZernikeIso, 10, Target::kBrdf)));

// rel_rms of f against the analytic truth at fresh uniform pairs with
// theta_i, theta_o <= 80 degrees (issue 17's score).
double FreshRelRms(const Model& m, double rho_s, double rough) {
  const auto brdf = MakeAnalyticBrdf(BrdfModel::kCookTorrance, {{"rho_s", rho_s}, {"m", rough}});
  const hsh::DirectionPairs all = testing::UniformPairs(40000, 77);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index s = 0; s < all.size(); ++s)
    if (all.theta_i[s] <= 80 * hsh::kDegree && all.theta_o[s] <= 80 * hsh::kDegree) keep.push_back(s);
  const Eigen::Index n = static_cast<Eigen::Index>(keep.size());
  hsh::DirectionPairs x(n);
  for (Eigen::Index k = 0; k < n; ++k) x.set(k, all.in(keep[size_t(k)]), all.out(keep[size_t(k)]));
  const Eigen::VectorXd f = brdf->Evaluate(x).col(0);
  return std::sqrt((PredictBrdf(m, x).col(0) - f).cwiseQuotient(f).squaredNorm() / double(n));
}

// Why --auto fits brdf-coscos-soft rather than brdf-coscos (model.h): a
// cos-cos model's albedo grows as 1 / cos theta_i at the horizon unless g is
// tied to 0 there, and the plausible fit's albedo rows up to 89.95 degrees
// do tie it, at a cost in accuracy everywhere; the soft factor keeps f
// finite at the horizon, so the same constraints cost (almost) nothing.
// Sharp lobe, halfdiff-hsh order 14, warp 0.5, caps 4:2 (120 functions,
// --auto's choice at --max-coefficients 120, docs/HALFDIFF_AUTO.md).
TEST(PlausibleFit, TheSoftCosineTargetKeepsItsAccuracyUnderTheConstraints) {
  const double rho_s = 0.458, rough = 0.125;
  const Measurements data = CookTorrance(rho_s, rough, 30000, 5);
  FitOptions o;
  o.family = hsh::Family::kHalfDiffHsh;
  o.order = 14;
  o.theta_h_warp = 0.5;
  o.caps = {4, 2};
  o.nonreciprocal_check = false;
  o.physical_checks = false;
  std::map<Target, std::pair<double, double>> err;  // free, plausible
  Model soft_plausible;
  for (const Target t : {Target::kBrdfCosCos, Target::kBrdfCosCosSoft}) {
    o.target = t;
    o.plausible = false;
    const FitReport free = Fit(data, o);
    o.plausible = true;
    const FitReport plausible = Fit(data, o);
    err[t] = {FreshRelRms(free.model, rho_s, rough), FreshRelRms(plausible.model, rho_s, rough)};
    if (t == Target::kBrdfCosCosSoft) soft_plausible = plausible.model;
  }
  const auto [cc_free, cc_plausible] = err[Target::kBrdfCosCos];
  const auto [soft_free, soft_plausible_err] = err[Target::kBrdfCosCosSoft];
  // Measured (1 % noise, 30k samples): brdf-coscos 1.5 % free, 3.9 %
  // constrained; soft 1.4 % both. The factors leave room for the noise of
  // another seed and kernel, well clear of the 2.5x the cos-cos bound costs.
  EXPECT_LE(soft_free, 1.2 * cc_free);
  EXPECT_LE(soft_plausible_err, 1.1 * soft_free);
  EXPECT_LT(soft_plausible_err, 0.6 * cc_plausible);
  // ... and its albedo stays bounded up to the horizon itself (the
  // constraint rows go to 90 degrees; 1e-3: the two rules, as above).
  for (double deg : {85.0, 89.0, 89.9, 90.0}) EXPECT_LE(AlbedoAt(soft_plausible, deg * hsh::kDegree), 1.001) << deg;
  EXPECT_GE(OnIndependentPairs(soft_plausible).min, -1e-4 * OnIndependentPairs(soft_plausible).max);
}

TEST(PlausibleFit, InactiveConstraintsLeaveTheFitUnchanged) {
  // Oren-Nayar is smooth and positive: its fit needs no constraint.
  const auto brdf = MakeAnalyticBrdf(BrdfModel::kOrenNayar);
  Measurements data;
  data.x = testing::UniformPairs(3000, 11);
  data.value = brdf->Evaluate(data.x);
  data.channels = {"value"};
  FitOptions o;
  o.order = 4;
  const FitReport free = Fit(data, o);
  o.plausible = true;
  const FitReport plausible = Fit(data, o);
  ASSERT_GT(free.physics.min_value, 0);
  EXPECT_FALSE(plausible.plausible.active());
  EXPECT_EQ(plausible.plausible.rounds, 0);
  // Not one constraint added: the coefficients are the solver's, bit for bit.
  EXPECT_EQ((plausible.model.coefficients - free.model.coefficients).cwiseAbs().maxCoeff(), 0.0);
}

// PlausibleSolver keeps the sets and each solve's active constraints for the
// next (the folds of a cross-validation): the same problem again is solved
// in one round, to the cold solution; a fold's problem in no more rounds
// than cold, to the cold fold's quality.
TEST(PlausibleSolver, WarmStartsReachTheColdSolutionsInFewerRounds) {
  const Measurements data = CookTorrance(0.458, 0.125, 4000, 5);
  const auto basis = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 6, hsh::Part::kReciprocal, 0.5);
  auto normal = [&](Eigen::Index n) {  // of the first n samples
    hsh::DirectionPairs x(n);
    for (Eigen::Index s = 0; s < n; ++s) x.set(s, data.x.in(s), data.x.out(s));
    return AccumulateNormalEquations(*basis, x, data.value.topRows(n), Eigen::VectorXd::Ones(n));
  };
  const Eigen::VectorXd penalty = Eigen::VectorXd::Constant(basis->size(), 1e-6);
  auto unconstrained = [&](const NormalEquations& ne) {
    Eigen::MatrixXd N = ne.G;
    N.diagonal() += penalty;
    return Eigen::MatrixXd(N.llt().solve(ne.B));
  };
  const NormalEquations all = normal(4000), fold = normal(3200);
  internal::PlausibleSolver solver(*basis, Target::kBrdf, 1.0);
  Eigen::MatrixXd cold = unconstrained(all), warm = cold;
  const PlausibleFit rc = solver.Constrain(all.G, penalty, all.yy.sum(), &cold);
  ASSERT_TRUE(rc.converged);
  ASSERT_GT(rc.rounds, 2);  // the cold solve needs rounds (else this test could not fail)
  const PlausibleFit rw = solver.Constrain(all.G, penalty, all.yy.sum(), &warm);
  // Round 0 solves with the last active set, round 1 finds nothing to add.
  EXPECT_EQ(rw.rounds, 1);
  EXPECT_EQ(rw.active_nonnegative, rc.active_nonnegative);
  // The same active constraints give the same least-distance problem: the
  // solutions differ by its rounding, amplified by the normal matrix's
  // conditioning (~1e6 here): 1e-8 of the coefficients' size.
  EXPECT_LT((warm - cold).norm(), 1e-8 * cold.norm());

  Eigen::MatrixXd fold_warm = unconstrained(fold), fold_cold = fold_warm;
  const PlausibleFit fw = solver.Constrain(fold.G, penalty, fold.yy.sum(), &fold_warm);
  internal::PlausibleSolver fresh(*basis, Target::kBrdf, 1.0);
  const PlausibleFit fc = fresh.Constrain(fold.G, penalty, fold.yy.sum(), &fold_cold);
  ASSERT_TRUE(fw.converged && fc.converged);
  EXPECT_LE(fw.rounds, fc.rounds);
  // Both are the fold's constrained minimum, each to the generation's
  // tolerances (violations of 1e-7, dips of 1e-6 of max f): their
  // objectives agree to 1 % of the increase the constraints cost.
  EXPECT_NEAR(fw.objective_increase, fc.objective_increase, 1e-2 * fc.objective_increase);
}

// Warm-start slots (internal/plausible_fit.h): a solve from a slot starts
// where the solve recorded there ended, whatever was solved since; a slot
// nothing recorded under starts cold.
TEST(PlausibleSolver, SlotsKeepEachProblemsWarmStart) {
  const Measurements data = CookTorrance(0.458, 0.125, 4000, 5);
  const auto basis = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 6, hsh::Part::kReciprocal, 0.5);
  auto normal = [&](Eigen::Index b, Eigen::Index n) {  // of samples [b, b + n)
    hsh::DirectionPairs x(n);
    for (Eigen::Index s = 0; s < n; ++s) x.set(s, data.x.in(b + s), data.x.out(b + s));
    return AccumulateNormalEquations(*basis, x, data.value.middleRows(b, n), Eigen::VectorXd::Ones(n));
  };
  const Eigen::VectorXd penalty = Eigen::VectorXd::Constant(basis->size(), 1e-6);
  auto unconstrained = [&](const NormalEquations& ne) {
    Eigen::MatrixXd N = ne.G;
    N.diagonal() += penalty;
    return Eigen::MatrixXd(N.llt().solve(ne.B));
  };
  const NormalEquations a = normal(0, 3200), b = normal(800, 3200);
  internal::PlausibleSolver solver(*basis, Target::kBrdf, 1.0);
  EXPECT_FALSE(solver.Has(0));
  Eigen::MatrixXd ca = unconstrained(a), cb = unconstrained(b);
  const PlausibleFit ra = solver.Constrain(a.G, penalty, a.yy.sum(), &ca, {internal::PlausibleSolver::kLast, 0});
  const PlausibleFit rb = solver.Constrain(b.G, penalty, b.yy.sum(), &cb, {internal::PlausibleSolver::kLast, 1});
  ASSERT_TRUE(ra.converged && rb.converged);
  ASSERT_GT(ra.rounds, 2);  // cold solves need rounds (else this test could not fail)
  ASSERT_GT(rb.rounds, 2);
  EXPECT_TRUE(solver.Has(0) && solver.Has(1));
  EXPECT_FALSE(solver.Has(internal::PlausibleSolver::kLast)) << "nothing recorded under kLast";
  // Problem a again, from slot 0 (b was solved since): its own active set,
  // so one round to the same solution (the tolerance of
  // WarmStartsReachTheColdSolutionsInFewerRounds: the LDP's rounding
  // amplified by the normal matrix's conditioning).
  Eigen::MatrixXd again = unconstrained(a);
  const PlausibleFit r2 = solver.Constrain(a.G, penalty, a.yy.sum(), &again, {0, 0});
  EXPECT_EQ(r2.rounds, 1);
  EXPECT_EQ(r2.active_nonnegative, ra.active_nonnegative);
  EXPECT_LT((again - ca).norm(), 1e-8 * ca.norm());
  // From an empty slot: the cold solve, round for round.
  Eigen::MatrixXd cold = unconstrained(a);
  const PlausibleFit r3 = solver.Constrain(a.G, penalty, a.yy.sum(), &cold, {7, 7});
  EXPECT_EQ(r3.rounds, ra.rounds);
  EXPECT_EQ((cold - ca).cwiseAbs().maxCoeff(), 0.0);
  // Serves: this basis, target and bound only.
  EXPECT_TRUE(solver.Serves(*basis, Target::kBrdf, 1.0));
  EXPECT_FALSE(solver.Serves(*basis, Target::kBrdfCosCos, 1.0));
  EXPECT_FALSE(solver.Serves(*basis, Target::kBrdf, 1.5));
  EXPECT_FALSE(solver.Serves(*hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 6, hsh::Part::kReciprocal, 1.0),
                             Target::kBrdf, 1.0));
  EXPECT_FALSE(solver.Serves(*hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 5, hsh::Part::kReciprocal, 0.5),
                             Target::kBrdf, 1.0));
}

// Solves that start from one slot and record under their own do not depend
// on each other: the same coefficients, bit for bit, whether run one after
// another in either order or at once on two threads (a plausible fit's
// validation folds, cross_validation.h).
TEST(PlausibleSolver, SolvesFromOneSlotDoNotDependOnTheirSchedule) {
  const Measurements data = CookTorrance(0.458, 0.125, 3000, 7);
  const auto basis = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 5, hsh::Part::kReciprocal, 0.5);
  const Eigen::VectorXd penalty = Eigen::VectorXd::Constant(basis->size(), 1e-6);
  std::vector<NormalEquations> ne;
  for (Eigen::Index b : {0, 600, 1200}) {
    hsh::DirectionPairs x(1800);
    for (Eigen::Index s = 0; s < 1800; ++s) x.set(s, data.x.in(b + s), data.x.out(b + s));
    ne.push_back(AccumulateNormalEquations(*basis, x, data.value.middleRows(b, 1800), Eigen::VectorXd::Ones(1800)));
  }
  auto unconstrained = [&](const NormalEquations& e) {
    Eigen::MatrixXd N = e.G;
    N.diagonal() += penalty;
    return Eigen::MatrixXd(N.llt().solve(e.B));
  };
  // Three schedules of problems 1 and 2, each from problem 0's solution (kLast).
  std::vector<Eigen::MatrixXd> c[3];
  for (int run = 0; run < 3; ++run) {
    internal::PlausibleSolver solver(*basis, Target::kBrdf, 1.0);
    Eigen::MatrixXd c0 = unconstrained(ne[0]);
    solver.Constrain(ne[0].G, penalty, 1.0, &c0);
    c[run] = {unconstrained(ne[1]), unconstrained(ne[2])};
    auto solve = [&](int k) {
      solver.Constrain(ne[k + 1].G, penalty, 1.0, &c[run][k], {internal::PlausibleSolver::kLast, k});
    };
    if (run == 0) {
      solve(0);
      solve(1);
    } else if (run == 1) {
      solve(1);
      solve(0);
    } else {
      internal::ParallelFor(2, 2, solve);
    }
  }
  ASSERT_GT((c[0][0] - unconstrained(ne[1])).cwiseAbs().maxCoeff(), 0.0) << "the constraints must act";
  for (int run = 1; run < 3; ++run)
    for (int k = 0; k < 2; ++k) EXPECT_EQ((c[run][k] - c[0][k]).cwiseAbs().maxCoeff(), 0.0) << "run " << run << " problem " << k;
}

TEST(PlausibleFit, TheLogLinkIsRefusedWithAReason) {
  FitOptions o;
  o.plausible = true;
  o.link = Link::kLog;
  EXPECT_NE(o.Invalid().find("log link"), std::string::npos);
  o.link = Link::kIdentity;
  EXPECT_EQ(o.Invalid(), "");
  o.max_albedo = 0;
  EXPECT_NE(o.Invalid().find("max_albedo"), std::string::npos);
}

}  // namespace
}  // namespace hshfit
