// Model selection (fit --auto): the smallest model the data support.
#include "hshfit/model_selection.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "hsh/basis.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/corruption.h"
#include "hshfit/error_measures.h"
#include "hshfit/fit.h"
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

FitOptions Fixed(const Candidate& c) {
  FitOptions o;
  o.family = c.family;
  o.order = c.order;
  o.target = c.target;
  o.regulariser = Regulariser::kSmoothness;
  o.lambda = c.lambda;
  o.solver.solver = Solver::kCod;
  o.physical_checks = o.nonreciprocal_check = o.covariance = false;
  return o;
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
}

TEST(ModelSelection, IsotropicDataGetsAnIsotropicFamilyOfTheRightSize) {
  const BrdfParameters p = {};  // skin means
  const Measurements m = Synth("cook-torrance", p, 4000, 2, 0.01);
  AutoOptions o;
  o.max_coefficients = 200;
  const AutoReport r = SelectModel(m, o);
  EXPECT_TRUE(hsh::IsIsotropic(r.chosen.family)) << hsh::ToString(r.chosen.family);
  // On fresh samples, compare the chosen model with every order of its
  // family and quantity (each at its own CV lambda).
  const auto truth = MakeAnalyticBrdf("cook-torrance", p);
  SamplingOptions so;
  so.count = 8000;
  so.seed = 77;
  const hsh::DirectionPairs fresh = Sample(Sampling::kUniform, so);
  const double chosen = FreshRelRms(Fit(m, Fixed(r.chosen)).model, *truth, fresh);
  double best = 1e300;
  std::vector<std::pair<int, double>> by_order;
  for (const Candidate& c : r.candidates) {
    if (c.family != r.chosen.family || c.target != r.chosen.target) continue;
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
  EXPECT_LE(r.chosen.order, needed + 1);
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
}

}  // namespace
}  // namespace hshfit
