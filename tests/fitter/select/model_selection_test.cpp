// Model selection (fit --auto): the smallest model the data support.
#include "hshfit/model_selection.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <numeric>
#include <filesystem>
#include <sstream>

#include "hsh/basis.h"
#include "hsh/error.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/coefficient_pruning.h"
#include "hshfit/corruption.h"
#include "hshfit/error_measures.h"
#include "hshfit/fit.h"
#include "hshfit/fit_target.h"
#include "hshfit/importers.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/sampling.h"

namespace hshfit {
namespace {

Measurements Synth(const std::string& model, const BrdfParameters& p, int n, std::uint64_t seed, double noise) {
  const auto brdf = MakeAnalyticBrdf(model, p);
  SamplingOptions so;
  so.count = n;
  so.seed = seed;
  Measurements m;
  m.x = Sample(Sampling::kUniform, so);
  m.value = brdf->Evaluate(m.x);
  m.channels = {"value"};
  if (noise > 0) AddRelativeNoise(&m, noise, seed + 100);
  return m;
}

// rel_rms on fresh samples with theta <= 85 degrees (the selection's score domain).
double FreshRelRms(const Model& model, const AnalyticBrdf& truth, const hsh::DirectionPairs& fresh) {
  std::vector<Eigen::Index> keep;
  const double lim = 85 * hsh::kPi / 180;
  for (Eigen::Index s = 0; s < fresh.size(); ++s)
    if (fresh.theta_i[s] <= lim && fresh.theta_o[s] <= lim) keep.push_back(s);
  hsh::DirectionPairs x(static_cast<Eigen::Index>(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) x.set(k, fresh.in(keep[k]), fresh.out(keep[k]));
  return MeasureErrors(PredictBrdf(model, x).col(0), truth.Evaluate(x)).rel_rms;
}

// The fit of candidate c as the library maps it (cod, no checks: quick).
// The scoring only: no pruning, no stability check (the tests that compare
// two selections' candidates).
AutoOptions ScoringOnly(int max_coefficients) {
  AutoOptions o;
  o.max_coefficients = max_coefficients;
  o.prune = false;
  o.check_stability = false;
  return o;
}

FitOptions Fixed(const Candidate& c) {
  FitOptions o;
  o.solver.solver = Solver::kCod;
  o.physical_checks = o.nonreciprocal_check = o.covariance = false;
  return CandidateFitOptions(c, o);
}

TEST(ModelSelection, ChosenFitOptionsAreTheChoiceWithItsKeptFunctionsAndFolds) {
  AutoReport r;
  r.chosen = {hsh::Family::kZernikeIso, Target::kBrdfCosCos, 6, 30, 2.5e-6, 0.01, 0.001};
  r.fold_kind = FoldKind::kIncidence;
  r.n_folds = 3;
  r.fold = {0, 1, 2, 0, 1, 2};
  r.pruning.n_before = 30;
  r.pruning.n_after = 2;
  r.pruning.kept = {hsh::MakeBasis(hsh::Family::kZernikeIso, 6)->index()[0],
                    hsh::MakeBasis(hsh::Family::kZernikeIso, 6)->index()[5]};
  FitOptions base;
  base.use_sigma = false;
  base.physical_checks = false;
  const FitOptions o = ChosenFitOptions(r, base);
  EXPECT_EQ(o.family, hsh::Family::kZernikeIso);
  EXPECT_EQ(o.order, 6);
  EXPECT_EQ(o.target, Target::kBrdfCosCos);
  EXPECT_EQ(o.regulariser, Regulariser::kSmoothness);
  EXPECT_EQ(o.lambda_rule, LambdaRule::kFixed);
  EXPECT_EQ(o.lambda, 2.5e-6);
  EXPECT_EQ(o.solver.solver, Solver::kAuto);  // the default: it switches to cod itself when rank deficient
  EXPECT_TRUE(o.validate);
  EXPECT_EQ(o.validation_fold, r.fold);
  EXPECT_EQ(o.fold_kind, FoldKind::kIncidence);
  EXPECT_EQ(o.folds, 3);
  EXPECT_EQ(o.columns, r.pruning.kept);
  EXPECT_FALSE(o.use_sigma);  // the rest is the caller's
  EXPECT_FALSE(o.physical_checks);
  // Nothing pruned: every function of the order; an explicit solver is kept.
  r.pruning.n_after = 30;
  base.solver.solver = Solver::kLlt;
  const FitOptions full = ChosenFitOptions(r, base);
  EXPECT_TRUE(full.columns.empty());
  EXPECT_EQ(full.solver.solver, Solver::kLlt);
}

// Issue 17: the basis variant and the link of the choice reach the fit.
TEST(ModelSelection, ChosenFitOptionsCarryTheWarpAndTheLink) {
  AutoReport r;
  r.chosen = {hsh::Family::kHalfDiffHsh, Target::kBrdfCosCos, 4, 45, 0.0, 0.05, 0.002};
  r.chosen.theta_h_warp = 0.35;
  r.chosen.link = Link::kLog;
  r.pruning.n_before = r.pruning.n_after = 45;
  const FitOptions o = ChosenFitOptions(r, FitOptions());
  EXPECT_EQ(o.family, hsh::Family::kHalfDiffHsh);
  EXPECT_EQ(o.theta_h_warp, 0.35);
  EXPECT_EQ(o.link, Link::kLog);
  EXPECT_EQ(o.lambda_rule, LambdaRule::kFixed);  // the log link takes a fixed lambda
  EXPECT_EQ(o.Invalid(), "");
  EXPECT_EQ(VariantText(r.chosen), " warp 0.35 link log");
  r.chosen.theta_h_warp = 1.0;
  r.chosen.link = Link::kIdentity;
  EXPECT_EQ(VariantText(r.chosen), "");
}

// The half/difference selection of a sharp lobe (rho_s 0.458, m 0.125,
// issue 17) on 4000 noisy samples, up to order 4 (45 coefficients).
AutoOptions SharpLobeOptions() {
  AutoOptions o;
  o.families = {hsh::Family::kHalfDiffHsh};
  o.targets = {Target::kBrdfCosCos};
  o.max_coefficients = 45;
  o.test_anisotropy = false;
  o.check_stability = false;
  o.prune = false;
  o.halfdiff_caps = {{}};  // the warp and link tests compare uncapped bases
  return o;
}

const Measurements& SharpLobe() {
  static const Measurements m = Synth("cook-torrance", {{"rho_s", 0.458}, {"m", 0.125}}, 4000, 11, 0.01);
  return m;
}

// The candidate of `r` with these family, order, target, warp and link.
const Candidate* Find(const AutoReport& r, const Candidate& like, double warp, Link link) {
  for (const Candidate& c : r.candidates)
    if (c.family == like.family && c.order == like.order && c.target == like.target && c.theta_h_warp == warp &&
        c.link == link)
      return &c;
  return nullptr;
}

TEST(ModelSelection, SharpLobeGetsAWarpedBasisThatScoresBetterThanTheUnwarped) {
  AutoOptions o = SharpLobeOptions();
  o.links = {Link::kIdentity};
  const AutoReport r = SelectModel(SharpLobe(), o);
  EXPECT_EQ(r.theta_h_warps, o.theta_h_warps);
  EXPECT_LT(r.chosen.theta_h_warp, 1.0) << "chosen " << hsh::ToString(r.chosen.family) << " order " << r.chosen.order;
  const Candidate* plain = Find(r, r.chosen, 1.0, Link::kIdentity);
  ASSERT_NE(plain, nullptr);
  // Better by more than the two standard errors together: a real gain, not
  // fold noise.
  EXPECT_LT(r.chosen.score + r.chosen.score_se + plain->score_se, plain->score)
      << "warp " << r.chosen.theta_h_warp << ": " << r.chosen.score << " +- " << r.chosen.score_se
      << ", unwarped: " << plain->score << " +- " << plain->score_se;
  // Every warp of the grid was scored at every order.
  for (double g : o.theta_h_warps)
    for (int n = 0; n <= r.chosen.order; ++n) {
      Candidate like = r.chosen;
      like.order = n;
      EXPECT_NE(Find(r, like, g, Link::kIdentity), nullptr) << "warp " << g << " order " << n;
    }
  // Deterministic: the same choice and the same scores, bit for bit.
  const AutoReport again = SelectModel(SharpLobe(), o);
  ASSERT_EQ(again.candidates.size(), r.candidates.size());
  for (size_t k = 0; k < r.candidates.size(); ++k) {
    EXPECT_EQ(again.candidates[k].score, r.candidates[k].score) << k;
    EXPECT_EQ(again.candidates[k].theta_h_warp, r.candidates[k].theta_h_warp) << k;
  }
  EXPECT_EQ(again.chosen.theta_h_warp, r.chosen.theta_h_warp);
  EXPECT_EQ(again.chosen.order, r.chosen.order);
}

TEST(ModelSelection, LogLinkIsScoredForTheBestCandidatesOnTheSameFolds) {
  AutoOptions o = SharpLobeOptions();
  o.theta_h_warps = {0.5};
  o.links = {Link::kIdentity, Link::kLog};  // asked for (not the default)
  o.log_link_candidates = 1;
  const AutoReport r = SelectModel(SharpLobe(), o);
  EXPECT_EQ(r.n_log_link_scored, 1);
  EXPECT_GT(r.log_link_time_s, 0.0);
  int n_log = 0;
  const Candidate* log = nullptr;
  for (const Candidate& c : r.candidates)
    if (c.link == Link::kLog) {
      ++n_log;
      log = &c;
    }
  ASSERT_EQ(n_log, 1);
  EXPECT_EQ(log->lambda, 0.0);
  // It is the log link of the best identity candidate.
  const Candidate* identity = Find(r, *log, 0.5, Link::kIdentity);
  ASSERT_NE(identity, nullptr);
  for (const Candidate& c : r.candidates) {
    if (c.link != Link::kIdentity) continue;
    EXPECT_LE(identity->score, c.score);
  }
  // On a sharp lobe exp(B c) fits better than B c at the same size (issue
  // 17's probe: 3.7 % against 4.05 % at 112 coefficients): by more than the
  // two standard errors together.
  EXPECT_LT(log->score + log->score_se + identity->score_se, identity->score)
      << "log " << log->score << " +- " << log->score_se << ", identity " << identity->score << " +- "
      << identity->score_se;
}

// Degree caps (basis.h): within 120 coefficients the capped family reaches
// order 14 in theta_h (p <= 4, |q| <= 2), which a sharp lobe needs; it is
// chosen, scores better than every uncapped candidate by more than the two
// standard errors together, and its caps reach the final fit and the model.
TEST(ModelSelection, SharpLobeGetsDegreeCapsThatScoreBetterThanTheUncapped) {
  AutoOptions o = SharpLobeOptions();
  o.links = {Link::kIdentity};
  o.theta_h_warps = {0.5};
  o.max_coefficients = 120;
  o.halfdiff_caps = {{}, {4, 2}};
  o.plausible = false;  // the choice is the subject here, not the constrained final fit
  const AutoReport r = SelectModel(SharpLobe(), o);
  EXPECT_EQ(r.chosen.caps, (hsh::DegreeCaps{4, 2})) << "chosen order " << r.chosen.order;
  EXPECT_GT(r.chosen.order, 6) << "the uncapped family stops at order 6 within 120 coefficients";
  EXPECT_LE(r.chosen.n_coefficients, 120);
  const Candidate* plain = nullptr;
  for (const Candidate& c : r.candidates) {
    if (c.caps.any()) {
      EXPECT_TRUE(hsh::NormalizedCaps(c.order, c.caps) == c.caps) << "stored normalised";
      continue;
    }
    if (!plain || c.score < plain->score) plain = &c;
  }
  ASSERT_NE(plain, nullptr);
  EXPECT_LT(r.chosen.score + r.chosen.score_se + plain->score_se, plain->score)
      << "capped " << r.chosen.score << " +- " << r.chosen.score_se << ", best uncapped (order " << plain->order
      << "): " << plain->score << " +- " << plain->score_se;
  EXPECT_NE(VariantText(r.chosen).find("theta_d order 4 phi_d order 2"), std::string::npos) << VariantText(r.chosen);
  FitOptions base;
  base.physical_checks = false;
  base.nonreciprocal_check = false;
  const FitOptions fo = ChosenFitOptions(r, base);
  EXPECT_EQ(fo.caps, r.chosen.caps);
  const FitReport fit = Fit(SharpLobe(), fo);
  EXPECT_EQ(fit.model.caps, r.chosen.caps);
  EXPECT_EQ(fit.model.n_coefficients(), r.chosen.n_coefficients);
  EXPECT_EQ(fit.model.MakeBasis()->degree_caps(), r.chosen.caps);
}

// A Lambertian surface: the constant is the same function at every warp, so
// the tie goes to the unwarped basis (model_selection.h).
TEST(ModelSelection, LambertianDataKeepsTheUnwarpedBasis) {
  AutoOptions o;
  o.families = {hsh::Family::kHalfDiffHsh};
  o.max_coefficients = 45;
  o.prune = false;
  o.links = {Link::kIdentity, Link::kLog};  // the log link scored too, and still not chosen
  const AutoReport r = SelectModel(Synth("oren-nayar", {{"sigma", 0.0}}, 2000, 1, 0.01), o);
  EXPECT_EQ(r.chosen.order, 0);
  EXPECT_EQ(r.chosen.theta_h_warp, 1.0);
  EXPECT_EQ(r.chosen.link, Link::kIdentity);
  EXPECT_EQ(r.n_log_link_scored, o.log_link_candidates);
}

TEST(ModelSelection, InvalidOptionsOrMeasurementsAreDataErrorsNamingTheSetting) {
  const Measurements m = Synth("oren-nayar", {{"sigma", 0.0}}, 300, 5, 0.0);
  auto expect = [&](const AutoOptions& o, const Measurements& d, const std::string& part) {
    try {
      SelectModel(d, o);
      ADD_FAILURE() << part << ": no error";
    } catch (const hsh::Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  AutoOptions o;
  o.max_folds = 1;
  expect(o, m, "AutoOptions: max_folds");
  o = AutoOptions();
  o.score_max_theta = 0;
  expect(o, m, "AutoOptions: score_max_theta");
  o = AutoOptions();
  o.targets.clear();
  expect(o, m, "AutoOptions: targets");
  o = AutoOptions();
  o.theta_h_warps = {1.0, 0.0};
  expect(o, m, "AutoOptions: theta_h_warps must be in (0, 1]");
  o = AutoOptions();
  o.links = {Link::kLog};
  expect(o, m, "AutoOptions: links must include identity");
  Measurements bad = m;
  bad.x.theta_i[2] = 3.0;
  expect(AutoOptions(), bad, "SelectModel: measurements: row 2: theta_i");
}

TEST(ModelSelection, LambertianDataGetsOneCoefficient) {
  const Measurements m = Synth("oren-nayar", {{"sigma", 0.0}}, 2000, 1, 0.01);
  AutoOptions o;
  o.max_coefficients = 120;
  const AutoReport r = SelectModel(m, o);
  EXPECT_EQ(r.chosen.n_coefficients, 1);
  EXPECT_EQ(r.chosen.order, 0);
  EXPECT_EQ(r.fold_kind, FoldKind::kRandom);  // 2000 distinct incidences
  // The score is the 1 % noise (the constant is exact): 1e-3 allows the
  // sampling error of a 2000-sample rms estimate (~1.6 %) several times.
  EXPECT_NEAR(r.chosen.score, 0.01, 1e-3);
  EXPECT_EQ(r.pruning.n_after, 1);  // nothing left to prune
  EXPECT_TRUE(r.stability.supported) << r.stability.verdict;
  EXPECT_TRUE(r.stability.physics_pass) << "min f " << r.stability.physics.min_value << ", albedo "
                                        << r.stability.physics.albedo_max << " (limit " << r.stability.albedo_limit << ")";
}

// The data's own albedo level (Stability::data_albedo, which lifts the
// plausible fit's albedo bound above 1 when the data are brighter) is that
// of the least-squares constant of f cos theta_i cos theta_o: one grazing
// sample far above the rest (a sharp lobe's peak at cos theta_o = 1e-3)
// does not move it. Lambertian data: pi f = the albedo.
TEST(ModelSelection, OneGrazingSampleDoesNotLiftTheDataAlbedo) {
  Measurements m = Synth("oren-nayar", {{"sigma", 0.0}}, 2000, 1, 0.01);
  const double rho = hsh::kPi * m.value.col(0).mean();  // the albedo, up to the 1 % noise / sqrt(2000)
  std::vector<Eigen::Index> rows(m.size());
  std::iota(rows.begin(), rows.end(), 0);
  rows.push_back(0);
  m = m.Rows(rows);
  m.x.theta_o[m.size() - 1] = std::acos(1e-3);
  m.value(m.size() - 1, 0) = 1e4;  // the plain mean of f rises by 5 sr^-1: pi mean f ~ 16
  AutoOptions o;
  o.max_coefficients = 20;
  const AutoReport r = SelectModel(m, o);
  // The cos-cos weighted mean of the same noisy values: 1 % noise over an
  // effective ~1000 samples is 0.03 %; 0.5 % also allows the outlier's
  // weight (1e-6 of the total, times 1e4 / 0.16).
  EXPECT_NEAR(r.stability.data_albedo, rho, 5e-3 * rho);
  EXPECT_LT(r.stability.data_albedo, 1.0);
  EXPECT_EQ(r.max_albedo, 1.0);  // the plausible bound stays 1
}

// Issue 6 target on synthetic isotropic data with known noise: an isotropic
// family, whose fresh error is within 5 % of the best order's and whose order
// is at most one above the smallest order that gets there.
void ExpectIsotropicFamilyOfTheRightSize(const std::string& model, const BrdfParameters& p, int max_coefficients) {
  const Measurements m = Synth(model, p, 4000, 2, 0.01);
  AutoOptions o;
  o.max_coefficients = max_coefficients;
  const AutoReport r = SelectModel(m, o);
  EXPECT_TRUE(hsh::IsIsotropic(r.chosen.family)) << hsh::ToString(r.chosen.family);
  ASSERT_TRUE(r.anisotropy_tested);
  EXPECT_TRUE(r.anisotropy.determined) << r.anisotropy.reason;
  EXPECT_FALSE(r.anisotropy.anisotropic) << r.anisotropy.reason;
  EXPECT_TRUE(r.rejected.empty());
  // On fresh samples, compare the chosen model with every order of its
  // family, basis variant, link and quantity (each at its own CV lambda).
  const auto truth = MakeAnalyticBrdf(model, p);
  SamplingOptions so;
  so.count = 8000;
  so.seed = 77;
  const hsh::DirectionPairs fresh = Sample(Sampling::kUniform, so);
  const double chosen = FreshRelRms(Fit(m, Fixed(r.chosen)).model, *truth, fresh);
  double best = 1e300;
  std::vector<std::pair<int, double>> by_order;
  for (const Candidate& c : r.candidates) {
    if (c.family != r.chosen.family || c.target != r.chosen.target || c.theta_h_warp != r.chosen.theta_h_warp ||
        c.link != r.chosen.link)
      continue;
    const double e = FreshRelRms(Fit(m, Fixed(c)).model, *truth, fresh);
    by_order.push_back({c.order, e});
    best = std::min(best, e);
  }
  // Issue 6: within 5 % of the best order's fresh error ...
  EXPECT_LE(chosen, 1.05 * best) << "chosen order " << r.chosen.order;
  // ... and never more than one order larger than the smallest order that is
  // within 5 % of the best.
  int needed = 1000;
  for (const auto& [order, e] : by_order)
    if (e <= 1.05 * best) needed = std::min(needed, order);
  EXPECT_LE(r.chosen.order, needed + 1) << [&] {
    std::ostringstream os;
    os << hsh::ToString(r.chosen.family) << " " << ToString(r.chosen.target) << " chosen order " << r.chosen.order
       << " CV " << r.chosen.score << "; fresh rel_rms by order:";
    for (const auto& [order, e] : by_order) os << " " << order << ": " << e;
    return os.str();
  }();
}

TEST(ModelSelection, IsotropicDataGetsAnIsotropicFamilyOfTheRightSize) {
  EXPECT_NO_FATAL_FAILURE(ExpectIsotropicFamilyOfTheRightSize("cook-torrance", {}, 200));  // skin means
}

TEST(ModelSelection, OrenNayarGetsAnIsotropicFamilyOfTheRightSize) {
  // Defaults: rho 1, sigma 0.5, the Oren-Nayar.
  EXPECT_NO_FATAL_FAILURE(ExpectIsotropicFamilyOfTheRightSize("oren-nayar", {}, 200));
}

TEST(ModelSelection, AnisotropicDataGetsAnAnisotropicFamily) {
  const Measurements m = Synth("cook-torrance-aniso", {}, 3000, 3, 0.01);  // m_x 0.2, m_y 0.4
  AutoOptions o;
  o.max_coefficients = 120;
  const AutoReport r = SelectModel(m, o);
  ASSERT_TRUE(r.anisotropy_tested);
  EXPECT_TRUE(r.anisotropy.anisotropic) << r.anisotropy.reason;
  EXPECT_FALSE(hsh::IsIsotropic(r.chosen.family)) << hsh::ToString(r.chosen.family);
  // Every isotropic family is reported as rejected, none was scored.
  int n_iso = 0;
  for (hsh::Family f : hsh::AllFamilies()) n_iso += hsh::IsIsotropic(f);
  EXPECT_EQ(static_cast<int>(r.rejected.size()), n_iso);
  for (const Candidate& c : r.candidates) EXPECT_FALSE(hsh::IsIsotropic(c.family)) << hsh::ToString(c.family);
}

TEST(ModelSelection, ScoringOnTwoThreadsGivesTheSerialCandidatesBitForBit) {
  // Weighted data (sigma), so the two targets have their own Grams; every
  // family, a cap that keeps the run short.
  Measurements m = Synth("cook-torrance", {}, 1500, 6, 0.01);
  m.sigma = 0.01 * m.value.cwiseAbs().cwiseMax(1e-3);
  AutoOptions o = ScoringOnly(90);
  o.threads = 1;
  const AutoReport serial = SelectModel(m, o);
  o.threads = 2;
  const AutoReport parallel = SelectModel(m, o);
  ASSERT_GT(serial.candidates.size(), 20u);
  ASSERT_EQ(parallel.candidates.size(), serial.candidates.size());
  for (size_t i = 0; i < serial.candidates.size(); ++i) {
    const Candidate &a = serial.candidates[i], &b = parallel.candidates[i];
    EXPECT_EQ(a.family, b.family) << i;
    EXPECT_EQ(a.target, b.target) << i;
    EXPECT_EQ(a.order, b.order) << i;
    EXPECT_EQ(a.lambda, b.lambda) << i;
    EXPECT_EQ(a.score, b.score) << i;  // exact: no sum depends on the thread count
    EXPECT_EQ(a.score_se, b.score_se) << i;
  }
  EXPECT_EQ(parallel.chosen.family, serial.chosen.family);
  EXPECT_EQ(parallel.chosen.order, serial.chosen.order);
  o.threads = -1;
  EXPECT_THROW(SelectModel(m, o), hsh::Error);
}

TEST(ModelSelection, TargetsScoredTogetherGiveEachTargetsOwnCandidates) {
  // Unweighted data: the targets share one Gram, so the order scan sweeps
  // them on one regularisation path per fold and order (ScoreUnit), each
  // target stopping on its own; scored alone, each target has paths of its
  // own. The same candidates (orders, lambdas) and scores.
  const Measurements m = Synth("cook-torrance", {}, 1500, 6, 0.01);
  AutoOptions o = ScoringOnly(90);
  const AutoReport both = SelectModel(m, o);
  ASSERT_EQ(o.targets.size(), 2u);
  size_t n_alone = 0;
  for (Target t : o.targets) {
    AutoOptions one = o;
    one.targets = {t};
    const AutoReport alone = SelectModel(m, one);
    n_alone += alone.candidates.size();
    for (const Candidate& a : alone.candidates) {
      const auto b = std::find_if(both.candidates.begin(), both.candidates.end(), [&](const Candidate& c) {
        return c.family == a.family && c.target == a.target && c.order == a.order && c.theta_h_warp == a.theta_h_warp &&
               c.caps == a.caps && c.link == a.link;
      });
      ASSERT_NE(b, both.candidates.end()) << hsh::ToString(a.family) << " order " << a.order;
      EXPECT_EQ(b->lambda, a.lambda) << hsh::ToString(a.family) << " order " << a.order;
      // One factorisation either way; only products with more right-hand
      // sides round differently (1e-16 relative, amplified at lambda = 0 by
      // the Gram's condition, < (5e2)^2 here): far below the 1e-3 relative
      // gaps between neighbouring candidates' scores.
      EXPECT_NEAR(b->score, a.score, 1e-9 * a.score) << hsh::ToString(a.family) << " order " << a.order;
      EXPECT_NEAR(b->score_se, a.score_se, 1e-7 * a.score_se) << hsh::ToString(a.family) << " order " << a.order;
    }
  }
  EXPECT_EQ(n_alone, both.candidates.size());
}

TEST(ModelSelection, ScreeningDropsOnlyVariantsThatCannotBeChosen) {
  // Screening is off by default (model_selection.h: a screened variant can
  // still win). With screen_ratio 3 on Cook-Torrance: the families whose
  // probes (orders of <= 100 functions) score over 3 x worse than the best probe (the isotropic ones, at ~10 x,
  // against halfdiff-hsh) are not scored beyond them. The screened
  // selection's candidates are a subset of the full one's, with the same
  // scores; every candidate it leaves out scores above the full run's
  // one-SE threshold (so none could have been chosen); the choice is the
  // same.
  const Measurements m = Synth("cook-torrance", {}, 2500, 6, 0.01);
  AutoOptions o = ScoringOnly(200);
  o.theta_h_warps = {1.0};
  o.halfdiff_caps = {{}};
  const AutoReport all = SelectModel(m, o);  // the default: no screening
  o.screen_ratio = 3;
  const AutoReport screened = SelectModel(m, o);
  ASSERT_LT(screened.candidates.size(), all.candidates.size());
  ASSERT_FALSE(screened.screened.empty());  // the report names them
  EXPECT_NE(screened.FullReport().find("screened"), std::string::npos);
  EXPECT_TRUE(all.screened.empty());
  const auto same = [](const Candidate& a, const Candidate& b) {
    return a.family == b.family && a.target == b.target && a.order == b.order && a.theta_h_warp == b.theta_h_warp &&
           a.caps == b.caps && a.link == b.link;
  };
  for (const Candidate& c : screened.candidates) {
    const auto f = std::find_if(all.candidates.begin(), all.candidates.end(), [&](const Candidate& x) { return same(x, c); });
    ASSERT_NE(f, all.candidates.end()) << hsh::ToString(c.family) << " order " << c.order;
    // A probe scores the same folds on a basis of fewer functions: the
    // Grams' leading blocks round differently (~1e-16), amplified at
    // lambda = 0 by their condition (< (5e2)^2 here); see the joint-sweep
    // test above.
    EXPECT_NEAR(c.score, f->score, 1e-9 * f->score) << hsh::ToString(c.family) << " order " << c.order;
  }
  const double threshold = all.best.score + all.best.score_se;
  for (const Candidate& c : all.candidates) {
    const bool kept = std::any_of(screened.candidates.begin(), screened.candidates.end(),
                                  [&](const Candidate& x) { return same(x, c); });
    if (!kept) EXPECT_GT(c.score, threshold) << hsh::ToString(c.family) << " order " << c.order;
  }
  EXPECT_TRUE(same(screened.chosen, all.chosen));
  EXPECT_EQ(screened.chosen.lambda, all.chosen.lambda);
  o.screen_ratio = 0.5;
  EXPECT_THROW(SelectModel(m, o), hsh::Error);
}

TEST(ModelSelection, PruningShrinksTheModelWithinOneStandardError) {
  const Measurements m = Synth("cook-torrance", {}, 3000, 4, 0.01);
  int n_folds = 0;
  const std::vector<int> fold = MakeFolds(m.x, FoldKind::kRandom, 5, false, 1, &n_folds);
  // isotropic-hsh order 6 brdf-coscos (84 functions) at a light smoothing:
  // more functions than Cook-Torrance's lobe needs at this noise.
  const Pruning p = PruneCoefficients(m, hsh::Family::kIsotropicHsh, 6, Target::kBrdfCosCos, 1e-7, fold, n_folds);
  EXPECT_EQ(p.n_before, 84);
  EXPECT_LT(p.n_after, p.n_before);
  EXPECT_EQ(static_cast<int>(p.kept.size()), p.n_after);
  // The rule: never more than one standard error of CV error for the saving.
  EXPECT_LE(p.score_after, p.score_before + p.score_se_before);
  ASSERT_GE(p.path.size(), 2u);
  EXPECT_EQ(p.path.front().n_coefficients, 84);
  // The fit of the kept functions predicts fresh data as well as the CV
  // score says: its held-out rel_rms over all samples is finite and the
  // model has exactly the kept functions.
  AutoReport selection;
  selection.chosen = {hsh::Family::kIsotropicHsh, Target::kBrdfCosCos, 6, 84, 1e-7, 0, 0};
  selection.pruning = p;
  selection.fold = fold;
  selection.n_folds = n_folds;
  FitOptions base;
  base.physical_checks = false;
  const FitReport f = Fit(m, ChosenFitOptions(selection, base));
  EXPECT_EQ(f.model.n_coefficients(), p.n_after);
  ASSERT_EQ(f.validation.size(), 1u);
  EXPECT_TRUE(std::isfinite(f.validation[0].rel_rms));
  for (int k = 0; k < p.n_after; ++k) EXPECT_EQ(f.model.index[k], p.kept[k]);
}

TEST(ModelSelection, PtfeAt532nmReachesTheReferenceLeaveOneIncidenceOutError) {
  const std::string path = std::string(HSH_SHARED_DATA) + "/ptfe-nist/PTFE.data.csv";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  const Measurements all = Import(path);
  const Measurements m = all.Channel(all.ChannelIndex("532nm"));
  const AutoReport r = SelectModel(m, AutoOptions());
  EXPECT_EQ(r.fold_kind, FoldKind::kIncidence);
  EXPECT_EQ(r.n_folds, 6);  // leave-one-incidence-out
  // Issue 6 target: leave-one-incidence-out rel_rms <= 1.25 % (a reference
  // computation reached 1.21 % with a smoothed 30-term isotropic Zernike).
  FitOptions o = Fixed(r.chosen);
  o.validate = true;
  o.fold_kind = r.fold_kind;
  o.folds = r.n_folds;
  o.physical_checks = true;
  const FitReport f = Fit(m, o);
  EXPECT_LE(f.validation[0].rel_rms, 0.0125) << hsh::ToString(r.chosen.family) << " order " << r.chosen.order;
  // No blow-up between the measured incidences: positive everywhere, albedo < 1.
  EXPECT_GT(f.physics.min_value, 0.0);
  EXPECT_LT(f.physics.albedo_max, 1.0);
  EXPECT_TRUE(r.stability.supported) << r.stability.verdict;
  EXPECT_FALSE(r.anisotropy.determined);  // every incidence at phi_i = 0
  EXPECT_LE(r.pruning.score_after, r.pruning.score_before + r.pruning.score_se_before);
  // The auto model is the pruned one: it meets the target too.
  const FitReport kept = Fit(m, ChosenFitOptions(r, FitOptions()));
  EXPECT_LE(kept.validation[0].rel_rms, 0.0125) << r.pruning.n_after << " of " << r.pruning.n_before << " functions";
  EXPECT_GT(kept.physics.min_value, 0.0);
  EXPECT_LT(kept.physics.albedo_max, 1.0);
}

TEST(ModelSelection, RetroReflectiveTapeStaysSmallAndSaysTheDataCannotSupportAHighOrder) {
  const std::string path = std::string(HSH_SHARED_DATA) + "/alta-retro/retro-3M-jaune.dat";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  const Measurements all = Import(path);
  // Every 3rd sample (about 2400 at the 3 incidences) keeps the test at a
  // few seconds; the verdict is the same on all samples (docs/MODEL_SELECTION.md).
  std::vector<Eigen::Index> rows;
  for (Eigen::Index s = 0; s < all.size(); s += 3) rows.push_back(s);
  const Measurements m = all.Rows(rows);
  AutoOptions o;
  o.max_coefficients = 220;
  const AutoReport r = SelectModel(m, o);
  EXPECT_EQ(r.fold_kind, FoldKind::kIncidence);
  EXPECT_FALSE(r.stability.supported);
  EXPECT_NE(r.stability.verdict.find("cannot support a high order"), std::string::npos) << r.stability.verdict;
  EXPECT_TRUE(r.stability.fallback);
  // Stable: a small model that passes the physical checks.
  EXPECT_LE(r.chosen.n_coefficients, 10) << hsh::ToString(r.chosen.family) << " order " << r.chosen.order;
  EXPECT_TRUE(r.stability.physics_pass) << "min f " << r.stability.physics.min_value << ", albedo "
                                        << r.stability.physics.albedo_max << " (limit " << r.stability.albedo_limit
                                        << "), far ratio " << r.stability.physics.far_max_ratio << ": "
                                        << r.stability.verdict;
}

}  // namespace
}  // namespace hshfit

namespace hshfit {
namespace {

// FitChosen (model_selection.h) reuses the selection's constrained solver:
// its sets, the final fit warm-started from the selection's fold solutions,
// each validation fold from the selection's solution of the same fold. It
// fits the model Fit(ChosenFitOptions) fits, in fewer constraint rounds.
TEST(ModelSelection, FitChosenSharesTheSelectionsConstrainedWorkForTheSameModel) {
  AutoOptions o = SharpLobeOptions();
  o.theta_h_warps = {0.5};
  o.check_stability = true;
  o.prune = true;  // pruning judged under the constraints: the selection's constrained fold fits
  const AutoReport r = SelectModel(SharpLobe(), o);
  ASSERT_TRUE(r.plausible);
  ASSERT_NE(r.work, nullptr) << "no constrained scores to share: " << r.pruning_verdict;
  FitOptions base;
  base.physical_checks = false;
  base.nonreciprocal_check = false;
  const FitReport shared = FitChosen(SharpLobe(), r, base);
  const FitReport alone = Fit(SharpLobe(), ChosenFitOptions(r, base));
  ASSERT_TRUE(shared.plausible.applied && alone.plausible.applied);
  ASSERT_TRUE(shared.plausible.converged && alone.plausible.converged);
  ASSERT_TRUE(alone.plausible.active()) << "the constraints must act (else nothing is shared)";
  EXPECT_EQ(shared.model.index, alone.model.index);
  EXPECT_EQ(shared.model.n_coefficients(), r.pruning.n_after);
  EXPECT_LT(shared.plausible.rounds, alone.plausible.rounds) << "the shared solve starts warm";
  // Both are the constrained minimum to the generation's tolerances
  // (violations of 1e-7, dips of 1e-6 of max f): the objectives agree to 1 %
  // of the increase the constraints cost (as PlausibleSolver's own warm
  // starts, plausible_fit_test.cpp), and the fitted values at the samples
  // (in the fitted quantity's units, f cos theta_i cos theta_o, where the
  // tolerances are stated) to 1 % of what the constraints change in them
  // (measured: 0.05 %; the constraints move g by 37 % of its largest value
  // here).
  EXPECT_NEAR(shared.plausible.objective_increase, alone.plausible.objective_increase,
              1e-2 * alone.plausible.objective_increase);
  ASSERT_EQ(r.chosen.target, Target::kBrdfCosCos);
  const Eigen::VectorXd cc = CosCos(SharpLobe().x);
  FitOptions free_options = ChosenFitOptions(r, base);
  free_options.plausible = false;
  free_options.validate = false;
  const Eigen::MatrixXd gs = cc.asDiagonal() * PredictBrdf(shared.model, SharpLobe().x),
                        ga = cc.asDiagonal() * PredictBrdf(alone.model, SharpLobe().x),
                        gu = cc.asDiagonal() * PredictBrdf(Fit(SharpLobe(), free_options).model, SharpLobe().x);
  const double effect = (gu - ga).cwiseAbs().maxCoeff();
  ASSERT_GT(effect, 1e-2 * ga.cwiseAbs().maxCoeff()) << "the constraints must change the model";
  EXPECT_LT((gs - ga).cwiseAbs().maxCoeff(), 1e-2 * effect);
  // The validation folds are the same constrained problems: the held-out
  // rel_rms within 5 % of each other (it is taken over every sample, grazing
  // included, where a brdf-coscos model divides tolerance-sized differences
  // of f cos cos by cos -> 0: docs/FITTER.md, "Plausible fits").
  ASSERT_EQ(shared.validation.size(), 1u);
  EXPECT_NEAR(shared.validation[0].rel_rms, alone.validation[0].rel_rms, 0.05 * alone.validation[0].rel_rms);
}

}  // namespace
}  // namespace hshfit
