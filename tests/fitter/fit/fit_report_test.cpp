// The one result type of a fit (fit.h): status and message, TryFit's failure
// as a result, the summaries and the JSON read from the same fields, and the
// per-channel means shared by the model attributes and the JSON.
#include <gtest/gtest.h>

#include "fit_test_util.h"
#include "hsh/error.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/fit.h"
#include "hshfit/report_json.h"

namespace hshfit {
namespace {

Measurements CookTorrance(Eigen::Index n, std::uint64_t seed) {
  Measurements m;
  m.x = testing::UniformPairs(n, seed);
  m.value = MakeAnalyticBrdf("cook-torrance", {})->Evaluate(m.x);
  m.channels = {"value"};
  return m;
}

FitOptions Quick(int order) {
  FitOptions o;
  o.order = order;
  o.physical_checks = false;
  o.nonreciprocal_check = false;
  return o;
}

TEST(FitReport, CleanFitIsOkWithNoMessage) {
  const FitReport r = Fit(CookTorrance(2000, 1), Quick(2));
  EXPECT_EQ(r.status, FitStatus::kOk);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(r.message, "");
}

TEST(FitReport, WarningsMakeTheStatusAndTheFirstIsTheMessage) {
  // 40 samples for 65 coefficients with a ridge penalty: fitted, but the
  // report must say the data cannot determine the model alone.
  FitOptions o = Quick(6);
  o.solver.solver = Solver::kCod;
  o.lambda = 1e-6;
  const FitReport r = Fit(CookTorrance(40, 2), o);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_EQ(r.status, FitStatus::kWarnings);
  EXPECT_EQ(r.message, r.warnings.front());
  EXPECT_NE(r.message.find("40 samples for"), std::string::npos) << r.message;
}

TEST(FitReport, TryFitReturnsAFailureThatFitThrows) {
  // 5 samples for 35 coefficients with Householder QR: Fit refuses (the
  // default auto would give the minimum-norm cod solution instead).
  const Measurements m = CookTorrance(5, 3);
  FitOptions o = Quick(4);
  o.solver.solver = Solver::kQr;
  std::string thrown;
  try {
    (void)Fit(m, o);
  } catch (const hsh::Error& e) {
    thrown = e.what();
  }
  ASSERT_FALSE(thrown.empty()) << "Fit should refuse 5 samples for 35 coefficients";
  const FitReport r = TryFit(m, o);
  EXPECT_EQ(r.status, FitStatus::kFailed);
  EXPECT_EQ(r.message, thrown);
  EXPECT_EQ(r.n_samples, 5);
  EXPECT_EQ(r.BriefReport(), "fit failed: " + thrown);
  // Invalid options are the caller's error, not a failed fit.
  FitOptions bad = o;
  bad.lambda = -1;
  EXPECT_THROW((void)TryFit(m, bad), hsh::Error);
}

TEST(FitReport, SummariesAndJsonReadTheSameFields) {
  FitOptions o = Quick(3);
  o.validate = true;
  const FitReport r = Fit(CookTorrance(3000, 4), o);
  const std::string brief = r.BriefReport();
  EXPECT_NE(brief.find("isotropic-hsh order 3: 20 coefficients x 1 channel(s) from 3000 samples, solver llt"),
            std::string::npos)
      << brief;
  const std::string full = r.FullReport();
  EXPECT_EQ(full.rfind(brief.substr(0, brief.find(';')), 0), 0u) << full;  // the same first line
  EXPECT_NE(full.find("held-out (5 random folds)"), std::string::npos) << full;
  const nlohmann::json j = FitReportJson(r);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["basis"], "isotropic-hsh");
  EXPECT_EQ(j["order"], 3);
  EXPECT_EQ(j["n_coefficients"], 20);
  EXPECT_EQ(j["solver"], "llt");  // the default auto on a well-conditioned design
  EXPECT_EQ(j["solver_reason"], r.solver_reason);
  EXPECT_NE(full.find("solver llt: auto: condition"), std::string::npos) << full;
  EXPECT_EQ(j["regulariser"], "ridge");
  // One mean over channels: the JSON, the model attributes and MeanTrain agree exactly.
  EXPECT_EQ(j["train"]["rel_rms"].get<double>(), r.MeanTrain().rel_rms);
  EXPECT_EQ(r.model.numbers.at("train_rel_rms"), r.MeanTrain().rel_rms);
  EXPECT_EQ(j["validation"]["rel_rms"].get<double>(), r.model.numbers.at("validation_rel_rms"));
}

TEST(FitReport, MeanOverChannelsAveragesAndKeepsTheLargestMaxRel) {
  // Channel a is a constant (fitted exactly at order 2), channel b the same
  // with one outlier: their errors differ by orders of magnitude.
  Measurements m;
  m.x = testing::UniformPairs(2000, 5);
  m.value = Eigen::MatrixXd::Constant(m.x.size(), 2, 0.3);
  m.value(0, 1) = 3.0;
  m.channels = {"a", "b"};
  const FitReport r = Fit(m, Quick(2));
  ASSERT_GT(r.channels[1].train.max_rel, 1e6 * r.channels[0].train.max_rel);
  const ErrorMeasures mean = r.MeanTrain();
  // The same arithmetic as the per-channel sums: equal to rounding.
  EXPECT_DOUBLE_EQ(mean.rms, 0.5 * (r.channels[0].train.rms + r.channels[1].train.rms));
  EXPECT_DOUBLE_EQ(mean.rel_rms, 0.5 * (r.channels[0].train.rel_rms + r.channels[1].train.rel_rms));
  EXPECT_EQ(mean.max_rel, r.channels[1].train.max_rel);
}

}  // namespace
}  // namespace hshfit
