// hshfit fit / eval / basis end to end: JSON contract keys, exit statuses,
// one-line errors, no partial output and nothing overwritten on failure.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "hshfit/csv_table.h"
#include "hshfit/measurement_file.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/model_file.h"
#include "internal/hdf5_util.h"
#include "run_hshfit.h"

namespace hshfit {
namespace {

using test::RunHshfit;
using test::TempDir;

class FitEval : public ::testing::Test {
 protected:
  void SetUp() override {
    data_ = dir_ / "ct.h5";
    fresh_ = dir_ / "fresh.h5";
    ASSERT_EQ(RunHshfit({"synth", "-o", data_, "--samples", "4000", "--noise", "0.01", "--seed", "3"}, dir_).status, 0);
    ASSERT_EQ(RunHshfit({"synth", "-o", fresh_, "--samples", "3000", "--seed", "4"}, dir_).status, 0);
  }
  TempDir dir_{"hshfit-fit-eval"};
  std::string data_, fresh_;
};

TEST_F(FitEval, FitJsonHasTheContractKeysAndEvalMatches) {
  const std::string model = dir_ / "m.h5";
  const auto r = RunHshfit({"fit", data_, "-o", model, "--basis", "isotropic-hsh", "--order", "4", "--json"}, dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"basis", "order", "n_coefficients", "lambda", "solver", "train", "time_s"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"rms", "nrmse", "rel_rms"}) EXPECT_TRUE(j["train"].contains(k)) << k;
  EXPECT_EQ(j["n_coefficients"], 35);  // (N+1)(N+2)(N+3)/6 at N = 4
  EXPECT_EQ(j["basis"], "isotropic-hsh");

  const auto e = RunHshfit({"eval", model, data_, "--json"}, dir_);
  ASSERT_EQ(e.status, 0) << e.err;
  const auto je = nlohmann::json::parse(e.out);
  for (const char* k : {"n_samples", "rms", "nrmse", "rel_rms", "max_rel"}) EXPECT_TRUE(je.contains(k)) << k;
  EXPECT_EQ(je["n_samples"], 4000);
  // eval at the training samples reproduces fit's training error (same
  // predictions, printed with full precision in JSON).
  EXPECT_NEAR(je["rms"].get<double>(), j["train"]["rms"].get<double>(), 1e-12 * j["train"]["rms"].get<double>());
  EXPECT_TRUE(je["channels"].contains("value"));
}

TEST_F(FitEval, EvalWritesPredictionsWithStandardErrors) {
  const std::string model = dir_ / "m.h5", csv = dir_ / "pred.csv";
  ASSERT_EQ(RunHshfit({"fit", data_, "-o", model, "--order", "3", "-q"}, dir_).status, 0);
  const auto e = RunHshfit({"eval", model, fresh_, "-o", csv}, dir_);
  ASSERT_EQ(e.status, 0) << e.err;
  const std::string text = test::Slurp(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')), "theta_i,phi_i,theta_o,phi_o,value_pred,value_se,value_lo,value_hi,value_measured");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3001);  // header + 3000 rows
}

TEST_F(FitEval, ModelFileRecordsProvenance) {
  const std::string model = dir_ / "m.h5";
  ASSERT_EQ(RunHshfit({"fit", data_, "-o", model, "--order", "2", "-q"}, dir_).status, 0);
  const auto i = RunHshfit({"info", model, "--json"}, dir_);
  ASSERT_EQ(i.status, 0) << i.err;
  const auto j = nlohmann::json::parse(i.out);
  EXPECT_EQ(j["kind"], "model");
  EXPECT_EQ(j["n_coefficients"], 10);
  const std::string dump = j.dump();
  for (const char* k : {"input_sha256", "command_line", "software_version", "condition", "rank"})
    EXPECT_NE(dump.find(k), std::string::npos) << k;
}

TEST_F(FitEval, FailuresLeaveNoOutputAndKeepExistingFiles) {
  const std::string model = dir_ / "m.h5";
  // Bad usage: exit 2.
  EXPECT_EQ(RunHshfit({"fit", data_, "-o", model, "--order", "-1"}, dir_).status, 2);
  EXPECT_EQ(RunHshfit({"fit", data_}, dir_).status, 2);
  // Bad input: exit 1, one line naming the problem, no file.
  auto r = RunHshfit({"fit", dir_ / "missing.h5", "-o", model}, dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("missing.h5"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  r = RunHshfit({"fit", data_, "-o", model, "--basis", "nope"}, dir_);
  EXPECT_EQ(r.status, 2);  // a bad option value is a usage error (CLI11 validator)
  EXPECT_NE(r.err.find("nope"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(model));
  // A rank-deficient unregularised LLT fit fails, and the existing model survives.
  ASSERT_EQ(RunHshfit({"fit", data_, "-o", model, "--order", "2", "-q"}, dir_).status, 0);
  const std::string before = test::Slurp(model);
  const std::string few = dir_ / "few.h5";
  ASSERT_EQ(RunHshfit({"synth", "-o", few, "--sampling", "few-incidence", "--samples", "3000"}, dir_).status, 0);
  r = RunHshfit({"fit", few, "-o", model, "--order", "8", "--solver", "llt", "-q"}, dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("rank deficient"), std::string::npos) << r.err;
  EXPECT_EQ(test::Slurp(model), before);
  for (const auto& f : std::filesystem::directory_iterator(dir_.path()))
    EXPECT_EQ(f.path().string().find(".tmp"), std::string::npos) << f.path();
  // eval refuses to overwrite its inputs.
  EXPECT_EQ(RunHshfit({"eval", model, data_, "-o", data_}, dir_).status, 1);
}

// Issue 16 item 4: eval's prediction interval columns <ch>_lo, <ch>_hi at
// --level (and /samples/lo, /samples/hi in HDF5 output) are the library's
// PredictInterval; the JSON reports their coverage; a level outside (0, 1)
// is a usage error that writes nothing.
TEST_F(FitEval, EvalWritesPredictionIntervalsAtTheLevel) {
  const std::string model = dir_ / "m.h5", csv = dir_ / "pred.csv", h5 = dir_ / "pred.h5";
  ASSERT_EQ(RunHshfit({"fit", data_, "-o", model, "--order", "4", "-q"}, dir_).status, 0);
  const auto e = RunHshfit({"eval", model, data_, "-o", csv, "--level", "0.9", "--json"}, dir_);
  ASSERT_EQ(e.status, 0) << e.err;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["level"], 0.9);
  // At the training samples a 90 % interval covers about 90 % (model bias of
  // order 4 on Cook-Torrance is in the residual noise model): a loose 80-99 %
  // only checks that it is an interval of the right kind, not calibration.
  EXPECT_GT(j["channels"]["value"]["coverage"].get<double>(), 0.8);
  EXPECT_LT(j["channels"]["value"]["coverage"].get<double>(), 0.99);
  const CsvTable t = ReadCsvTable(csv);
  const Model m = ReadModel(model);
  const Measurements x = ReadMeasurements(data_);
  const PredictionInterval iv = PredictInterval(m, x.x, 0.9);
  const Eigen::VectorXd lo = t.data.col(t.Column("value_lo")), hi = t.data.col(t.Column("value_hi"));
  // CSV text holds 17 significant digits: equal to the library to ~1e-16 relative.
  const double scale = iv.hi.cwiseAbs().maxCoeff();
  EXPECT_LT((lo - iv.lo.col(0)).cwiseAbs().maxCoeff(), 1e-13 * scale);
  EXPECT_LT((hi - iv.hi.col(0)).cwiseAbs().maxCoeff(), 1e-13 * scale);
  // HDF5 output: the same intervals as datasets with their level.
  ASSERT_EQ(RunHshfit({"eval", model, data_, "-o", h5, "--level", "0.9"}, dir_).status, 0);
  const h5::File f = h5::File::OpenRead(h5);
  EXPECT_EQ(f.ReadDoubles("/samples/lo"), iv.lo);
  EXPECT_EQ(f.ReadDoubles("/samples/hi"), iv.hi);
  EXPECT_EQ(f.ReadDouble("/samples/lo", "level"), 0.9);
  // Bad levels: exit 2, one line naming --level, no output, the old file kept.
  const std::string before = test::Slurp(csv), fresh_csv = dir_ / "new.csv";
  for (const char* bad : {"0", "1", "-0.5", "1.5", "nan", "inf", "x"}) {
    for (const std::string& out : {csv, fresh_csv}) {
      const auto r = RunHshfit({"eval", model, data_, "-o", out, "--level", bad}, dir_);
      EXPECT_EQ(r.status, 2) << bad;
      EXPECT_NE(r.err.find("--level"), std::string::npos) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
  }
  EXPECT_EQ(test::Slurp(csv), before);
  EXPECT_FALSE(std::filesystem::exists(fresh_csv));
  // A model file written before noise models (no /model/noise) evaluates with
  // the constant-noise fallback and says so in one stderr note.
  Model old = m;
  old.noise.resize(0, 0);
  const std::string old_path = dir_ / "old.h5", old_csv = dir_ / "old.csv";
  WriteModel(old_path, old);
  const auto o = RunHshfit({"eval", old_path, data_, "-o", old_csv, "--level", "0.9"}, dir_);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(o.err.find("note"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("constant"), std::string::npos) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  const CsvTable ot = ReadCsvTable(old_csv);
  const PredictionInterval oiv = PredictInterval(old, x.x, 0.9);
  EXPECT_LT((ot.data.col(ot.Column("value_hi")) - oiv.hi.col(0)).cwiseAbs().maxCoeff(), 1e-13 * scale);
}

// Issue 17: --theta-h-warp and --link log through fit, info and eval; the
// model file carries both, eval's predictions and standard errors use them.
TEST_F(FitEval, WarpedLogLinkedFitThroughTheCommandLine) {
  const std::string model = dir_ / "warped.h5", csv = dir_ / "pred.csv";
  const auto r = RunHshfit({"fit", data_, "-o", model, "--basis", "halfdiff-hsh", "--order", "3", "--theta-h-warp",
                            "0.5", "--link", "log", "--target", "brdf-coscos", "--json"},
                           dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["theta_h_warp"], 0.5);
  EXPECT_EQ(j["link"], "log");
  EXPECT_EQ(j["n_coefficients"], 24);
  EXPECT_GT(j["checks"]["min_value"].get<double>(), 0.0) << "exp(B c) is positive";
  const auto i = RunHshfit({"info", model, "--json"}, dir_);
  ASSERT_EQ(i.status, 0) << i.err;
  const auto ji = nlohmann::json::parse(i.out);
  EXPECT_EQ(ji["theta_h_warp"], 0.5);
  EXPECT_EQ(ji["link"], "log");
  const auto e = RunHshfit({"eval", model, data_, "--json", "-o", csv}, dir_);
  ASSERT_EQ(e.status, 0) << e.err;
  const auto je = nlohmann::json::parse(e.out);
  // The same predictions as the fit's training error (JSON prints full precision).
  EXPECT_NEAR(je["rms"].get<double>(), j["train"]["rms"].get<double>(), 1e-12 * j["train"]["rms"].get<double>());
  const std::string text = test::Slurp(csv);
  EXPECT_EQ(text.find("nan"), std::string::npos) << "standard errors and intervals are finite";
  // The unwarped identity-link fit is a different model.
  const auto p = RunHshfit({"fit", data_, "-o", dir_ / "plain.h5", "--basis", "halfdiff-hsh", "--order", "3",
                            "--target", "brdf-coscos", "--json"},
                           dir_);
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_NE(nlohmann::json::parse(p.out)["train"]["rms"], j["train"]["rms"]);
}

// Issue 17 item 3: --auto scores the warps and the log link; the choice
// reaches the fit, the JSON `auto` section and the model attribute auto_choice.
TEST_F(FitEval, AutoChoosesTheWarpAndTheLinkAndRecordsThem) {
  const std::string model = dir_ / "auto.h5";
  const auto r = RunHshfit({"fit", data_, "-o", model, "--auto", "--families", "halfdiff-hsh", "--max-coefficients",
                            "45", "--warps", "1,0.5", "--links", "identity,log", "--json", "-q"},
                           dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& chosen = j["auto"]["chosen"];
  EXPECT_EQ(j["auto"]["theta_h_warps"], nlohmann::json::array({1.0, 0.5}));
  EXPECT_EQ(j["auto"]["log_link"]["n_scored"], 1);  // --log-link-candidates' default: the best candidate only
  EXPECT_EQ(j["theta_h_warp"], chosen["theta_h_warp"]);
  EXPECT_EQ(j["link"], chosen["link"]);
  int n_warped = 0, n_log = 0;
  for (const auto& c : j["auto"]["candidates"]) {
    n_warped += c["theta_h_warp"] == 0.5;
    n_log += c["link"] == "log";
  }
  EXPECT_GT(n_warped, 0);
  EXPECT_EQ(n_log, 1);
  const auto i = RunHshfit({"info", model, "--json"}, dir_);
  ASSERT_EQ(i.status, 0) << i.err;
  const std::string choice = nlohmann::json::parse(i.out)["strings"]["auto_choice"];
  EXPECT_NE(choice.find("halfdiff-hsh order " + std::to_string(chosen["order"].get<int>())), std::string::npos)
      << choice;
  EXPECT_NE(choice.find("CV rel_rms"), std::string::npos) << choice;
}

// Degree caps (basis.h) through fit, info and eval: --theta-d-order and
// --phi-d-order keep (N + 1) x #{(p, q): p <= P, q even <= min(p, Q)}
// functions, the model file carries them, eval reproduces the fit.
TEST_F(FitEval, DegreeCappedFitThroughTheCommandLine) {
  const std::string model = dir_ / "capped.h5";
  const auto r = RunHshfit({"fit", data_, "-o", model, "--basis", "halfdiff-hsh", "--order", "9", "--theta-d-order",
                            "4", "--phi-d-order", "2", "--theta-h-warp", "0.5", "--target", "brdf-coscos", "--json"},
                           dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["n_coefficients"], 10 * 8);
  EXPECT_EQ(j["theta_d_order"], 4);
  EXPECT_EQ(j["phi_d_order"], 2);
  const auto i = RunHshfit({"info", model, "--json"}, dir_);
  ASSERT_EQ(i.status, 0) << i.err;
  const auto ji = nlohmann::json::parse(i.out);
  EXPECT_EQ(ji["theta_d_order"], 4);
  EXPECT_EQ(ji["phi_d_order"], 2);
  const auto e = RunHshfit({"eval", model, data_, "--json"}, dir_);
  ASSERT_EQ(e.status, 0) << e.err;
  // The same predictions as the fit's training error (JSON prints full precision).
  EXPECT_NEAR(nlohmann::json::parse(e.out)["rms"].get<double>(), j["train"]["rms"].get<double>(),
              1e-12 * j["train"]["rms"].get<double>());
}

TEST_F(FitEval, WarpAndLinkUsageErrors) {
  const std::string model = dir_ / "m.h5";
  struct Bad {
    std::vector<std::string> args;
    int status;
    const char* says;
  };
  const Bad bad[] = {
      {{"--basis", "isotropic-hsh", "--theta-h-warp", "0.5"}, 2, "half/difference"},
      {{"--basis", "halfdiff-hsh", "--theta-h-warp", "0"}, 2, "(0, 1]"},
      {{"--basis", "halfdiff-hsh", "--theta-h-warp", "1.5"}, 2, "(0, 1]"},
      {{"--auto", "--link", "log"}, 2, "restrict them with --warps and --links"},
      {{"--auto", "--links", "log"}, 2, "links must include identity"},
      {{"--auto", "--warps", "1,0"}, 2, "--warps"},
      {{"--auto", "--links", "identity,logit"}, 2, "unknown link 'logit'"},
      {{"--basis", "isotropic-hsh", "--theta-d-order", "1"}, 2, "half/difference"},
      {{"--basis", "halfdiff-hsh", "--phi-d-order", "-2"}, 2, "out of range (-1: none"},
      {{"--auto", "--theta-d-order", "1"}, 2, "restrict them with --degree-caps"},
      {{"--auto", "--degree-caps", "none,4-2"}, 2, "is not none or P:Q"},
      // Option values and combinations the fit cannot take are usage errors (exit 2).
      {{"--basis", "halfdiff-hsh", "--link", "logit"}, 2, "unknown link 'logit'"},
      {{"--basis", "halfdiff-hsh", "--link", "log", "--lambda-rule", "gcv"}, 2, "fixed --lambda"},
  };
  for (const Bad& b : bad) {
    std::vector<std::string> args = {"fit", data_, "-o", model, "--order", "2"};
    args.insert(args.end(), b.args.begin(), b.args.end());
    const auto r = RunHshfit(args, dir_);
    EXPECT_EQ(r.status, b.status) << b.says << ": " << r.err;
    EXPECT_NE(r.err.find(b.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(model)) << b.says;
  }
}

TEST_F(FitEval, PlausibleFitReportsItsConstraintsAndRefusesWhatItCannotTake) {
  const std::string model = dir_ / "m.h5";
  const auto r = RunHshfit({"fit", data_, "-o", model, "--order", "6", "--plausible", "--json"}, dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("plausible")) << r.out;
  EXPECT_GT(j["plausible"]["n_pairs"].get<int>(), 10000);
  EXPECT_GT(j["plausible"]["n_incidences"].get<int>(), 40);
  // The checks run on the constraint set (theta <= 89.9 degrees): what the
  // constraints enforce to 1e-7 of the largest value shows there as >= 0
  // to that level (values here are O(1) sr^-1).
  EXPECT_GE(j["checks"]["min_value"].get<double>(), -1e-6);
  EXPECT_LE(j["checks"]["albedo_max"].get<double>(), 1.0 + 1e-6);
  EXPECT_GE(j["plausible"]["objective_increase"].get<double>(), 0.0);
  std::filesystem::remove(model);
  struct Bad {
    std::vector<std::string> args;
    const char* says;
  };
  const Bad bad[] = {
      {{"--no-plausible"}, "only with --auto"},
      {{"--auto", "--plausible", "--no-plausible"}, "excludes --no-plausible"},
      {{"--plausible", "--basis", "halfdiff-hsh", "--link", "log"}, "identity link"},
      {{"--plausible", "--max-albedo", "0"}, "--max-albedo"},
  };
  for (const Bad& b : bad) {
    std::vector<std::string> args = {"fit", data_, "-o", model, "--order", "2"};
    args.insert(args.end(), b.args.begin(), b.args.end());
    const auto e = RunHshfit(args, dir_);
    EXPECT_EQ(e.status, 2) << b.says << ": " << e.err;
    EXPECT_NE(e.err.find(b.says), std::string::npos) << e.err;
    EXPECT_EQ(std::count(e.err.begin(), e.err.end(), '\n'), 1) << e.err;
    EXPECT_FALSE(std::filesystem::exists(model)) << b.says;
  }
}

TEST_F(FitEval, RankDeficientFitWarnsOnStderr) {
  const std::string few = dir_ / "few.h5", model = dir_ / "m.h5";
  ASSERT_EQ(RunHshfit({"synth", "-o", few, "--sampling", "few-incidence", "--samples", "3000"}, dir_).status, 0);
  const auto r = RunHshfit({"fit", few, "-o", model, "--order", "8", "--solver", "cod", "--json"}, dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LT(j["rank"].get<int>(), j["n_coefficients"].get<int>());
  EXPECT_NE(r.err.find("rank deficient"), std::string::npos) << r.err;
}

TEST_F(FitEval, LdltFallbackOnARankDeficientDesignIsInTheJsonWarnings) {
  const std::string few = dir_ / "few.h5", model = dir_ / "m.h5";
  ASSERT_EQ(RunHshfit({"synth", "-o", few, "--sampling", "few-incidence", "--samples", "3000"}, dir_).status, 0);
  const auto r = RunHshfit({"fit", few, "-o", model, "--order", "8", "--solver", "ldlt", "--json"}, dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  bool said = false;
  for (const auto& w : j["warnings"]) said |= w.get<std::string>().find("minimum-norm") != std::string::npos;
  EXPECT_TRUE(said) << r.out;
  EXPECT_NE(r.err.find("minimum-norm"), std::string::npos) << r.err;
}

TEST_F(FitEval, AutoReportsAnisotropyStabilityAndPruningAndEvalReadsThePrunedModel) {
  const std::string model = dir_ / "auto.h5";
  const auto r = RunHshfit({"fit", data_, "-o", model, "--auto", "--max-coefficients", "60", "--json"}, dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // CONVENTIONS 7 keys stay; the auto report adds its own (model_selection.h).
  for (const char* k : {"basis", "order", "n_coefficients", "lambda", "solver", "train", "time_s", "auto"})
    EXPECT_TRUE(j.contains(k)) << k;
  const auto& a = j["auto"];
  for (const char* k : {"chosen", "candidates", "anisotropy", "rejected", "stability", "pruning", "folds"})
    EXPECT_TRUE(a.contains(k)) << k;
  // synth's default Cook-Torrance is isotropic, sampled uniformly.
  EXPECT_EQ(a["anisotropy"]["tested"], true);
  EXPECT_EQ(a["anisotropy"]["determined"], true);
  EXPECT_EQ(a["anisotropy"]["anisotropic"], false) << a["anisotropy"]["reason"];
  EXPECT_EQ(a["stability"]["supported"], true);
  // The model file holds exactly the kept functions.
  EXPECT_EQ(j["n_coefficients"], a["pruning"]["n_after"]);
  EXPECT_EQ(a["pruning"]["n_dropped"].get<int>(),
            a["pruning"]["n_before"].get<int>() - a["pruning"]["n_after"].get<int>());
  EXPECT_LE(a["pruning"]["cv_rel_rms_after"].get<double>(),
            a["pruning"]["cv_rel_rms_before"].get<double>() + a["pruning"]["cv_rel_rms_se_before"].get<double>());
  const auto e = RunHshfit({"eval", model, data_, "--json"}, dir_);
  ASSERT_EQ(e.status, 0) << e.err;
  // eval at the training samples reproduces the fit's training error
  // (same predictions; 1e-10 allows the streamed vs direct summation order).
  const double train = j["train"]["rms"].get<double>();
  EXPECT_NEAR(nlohmann::json::parse(e.out)["rms"].get<double>(), train, 1e-10 * train);
  // The human report names the three verdicts.
  const auto h = RunHshfit({"fit", data_, "-o", model, "--auto", "--max-coefficients", "60", "-q"}, dir_);
  ASSERT_EQ(h.status, 0) << h.err;
  for (const char* k : {"anisotropy: ", "stability: ", "pruning: kept"}) EXPECT_NE(h.out.find(k), std::string::npos) << k;
}

TEST_F(FitEval, BasisCsvHeaderNamesFunctions) {
  const std::string csv = dir_ / "dirs.csv", out = dir_ / "b.csv";
  {
    std::ofstream f(csv);
    f << "theta_i,phi_i,theta_o,phi_o\n0.5,0,0.3,1\n0.2,1,1.0,2\n";
  }
  const auto r = RunHshfit({"basis", csv, "--basis", "helmholtz-hsh", "--order", "1", "-o", out, "--json"}, dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["n_functions"], 10);  // K(K+1)/2, K = 4
  const std::string text = test::Slurp(out);
  EXPECT_EQ(text.substr(0, text.find(',')), "0:0:0:0");
  EXPECT_EQ(RunHshfit({"basis", csv, "--basis", "isotropic-hsh", "--order", "200"}, dir_).status, 2);
}

}  // namespace
}  // namespace hshfit
