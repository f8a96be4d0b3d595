// Tests of `hshfit reciprocity` (fitter/cli/cmd_reciprocity.cpp): the JSON
// contract (CONVENTIONS 7), the no-pairs case, the human summary, exit
// statuses on bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/run_hshfit.h"

namespace hshfit {
namespace {

using test::RunHshfit;
using test::TempDir;

// Writes a synthetic Cook-Torrance file with hshfit synth.
void Synth(const TempDir& dir, const std::string& out, const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"synth", "-o", out, "--noise", "0.01", "--seed", "3"};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = RunHshfit(args, dir);
  ASSERT_EQ(r.status, 0) << r.err;
}

TEST(ReciprocityCli, JsonContract) {
  TempDir dir("recip");
  const std::string in = dir / "ct.h5";
  Synth(dir, in, {"--samples", "3000", "--nonreciprocal", "0.1"});
  const auto r = RunHshfit({"reciprocity", in, "--json"}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // one JSON object on stdout
  for (const char* key : {"violation_l2", "f_statistic", "p_value", "n_pairs", "pair_rel_diff_median",
                          "pair_rel_diff_p95", "channels", "by_incidence", "by_outgoing", "diagnosis"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j.at("basis"), "isotropic-hsh");
  EXPECT_EQ(j.at("order"), 6);
  EXPECT_EQ(j.at("target"), "brdf-coscos");
  EXPECT_EQ(j.at("n_samples"), 3000);
  // 10 % injected in the BRDF norm: clearly non-reciprocal, significant.
  EXPECT_GT(j.at("violation_l2").get<double>(), 0.02);
  EXPECT_LT(j.at("p_value").get<double>(), 1e-6);
  ASSERT_TRUE(j.at("channels").contains("value"));
  EXPECT_EQ(j.at("channels").at("value").at("violation_l2"), j.at("violation_l2"));  // one channel
  EXPECT_EQ(j.at("by_incidence").size(), 9u);  // 10-degree bins of uniform incidences
  EXPECT_TRUE(j.at("diagnosis").at("run").get<bool>());
  EXPECT_FALSE(j.at("diagnosis").at("mixup_found").get<bool>());
  // Issue 21's keys: the model fits, so it judges and decides.
  EXPECT_TRUE(j.at("model_test_valid").get<bool>()) << j.at("model_test_reason");
  EXPECT_FALSE(j.at("model_test_reason").get<std::string>().empty());
  EXPECT_TRUE(j.at("significant").get<bool>());
  EXPECT_EQ(j.at("verdict_from"), "model");
  EXPECT_TRUE(j.at("non_reciprocal").get<bool>());
  EXPECT_EQ(j.at("diagnosis").at("evidence"), "model");
  for (const char* key : {"pair_p_value", "pair_t_statistic", "pair_mean_oriented_diff", "pair_significant", "verdict"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j.at("diagnosis").at("variants").at(0).contains("pair_rel_diff_median"));
}

TEST(ReciprocityCli, GonioWithoutPairsSaysSo) {
  TempDir dir("recip");
  const std::string in = dir / "gonio.h5";
  Synth(dir, in, {"--sampling", "gonio"});  // theta_o midpoints never equal theta_i
  const auto j = RunHshfit({"reciprocity", in, "--order", "5", "--json"}, dir);
  ASSERT_EQ(j.status, 0) << j.err;
  const auto o = nlohmann::json::parse(j.out);
  EXPECT_EQ(o.at("n_pairs"), 0);
  EXPECT_TRUE(o.at("pair_rel_diff_median").is_null());
  EXPECT_TRUE(o.at("pair_rel_diff_p95").is_null());
  EXPECT_TRUE(o.at("p_value").is_number());  // the model-based answer is still there
  EXPECT_EQ(o.at("by_incidence_kind"), "measured incidences");
  EXPECT_EQ(o.at("by_incidence").size(), 6u);
  const auto h = RunHshfit({"reciprocity", in, "--order", "5"}, dir);
  ASSERT_EQ(h.status, 0) << h.err;
  EXPECT_NE(h.out.find("pair test: no pairs"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("model test: violation_l2"), std::string::npos) << h.out;
}

TEST(ReciprocityCli, CosineMixupVerdict) {
  TempDir dir("recip");
  const std::string in = dir / "mix.h5";
  Synth(dir, in, {"--samples", "3000", "--cosine-mixup"});
  const auto r = RunHshfit({"reciprocity", in}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("values look cosine-weighted"), std::string::npos) << r.out;
}

TEST(ReciprocityCli, ChannelAndErrors) {
  TempDir dir("recip");
  const std::string in = dir / "small.h5";
  Synth(dir, in, {"--samples", "100"});
  // 84 + 56 functions at order 6 need more than 100 samples: exit 1, one line.
  auto r = RunHshfit({"reciprocity", in}, dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("too few"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.out.empty());
  // A lower order works; --channel selects by name; an unknown one fails.
  r = RunHshfit({"reciprocity", in, "--order", "2", "--channel", "value", "--json"}, dir);
  EXPECT_EQ(r.status, 0) << r.err;
  r = RunHshfit({"reciprocity", in, "--order", "2", "--channel", "nope"}, dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("nope"), std::string::npos) << r.err;
  r = RunHshfit({"reciprocity", in, "--order", "2", "--tolerance-deg", "0"}, dir);
  EXPECT_EQ(r.status, 1);
  r = RunHshfit({"reciprocity", dir / "missing.h5"}, dir);
  EXPECT_EQ(r.status, 1);
  r = RunHshfit({"reciprocity"}, dir);  // no input: usage error
  EXPECT_EQ(r.status, 2);
}

TEST(ReciprocityCli, RetroTapeModelTestCannotJudgeThePairsDo) {
  // Issue 21 on the 3M tape: the reciprocal model leaves 70 % (order 6), so
  // significant is null and the pairs carry the verdict; relabelled as if
  // the stored f cos theta_o were f (the ALTA header says INV_STERADIAN),
  // the pairs find the cosine mix-up.
  const std::string tape = std::string(HSH_SHARED_DATA) + "/alta-retro/retro-3M-jaune.dat";
  if (!std::filesystem::exists(tape)) GTEST_SKIP() << "shared data absent: " << tape;
  TempDir dir("recip");
  auto r = RunHshfit({"reciprocity", tape, "--json"}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j.at("model_test_valid").get<bool>());
  EXPECT_NE(j.at("model_test_reason").get<std::string>().find("does not fit"), std::string::npos)
      << j.at("model_test_reason");
  EXPECT_TRUE(j.at("significant").is_null());
  EXPECT_TRUE(j.at("p_value").is_number());  // still reported
  EXPECT_EQ(j.at("verdict_from"), "pairs");
  EXPECT_EQ(j.at("diagnosis").at("evidence"), "pairs");
  EXPECT_FALSE(j.at("diagnosis").at("mixup_found").get<bool>());
  EXPECT_EQ(j.at("diagnosis").at("best"), "as-is");
  // The human summary says it in words.
  r = RunHshfit({"reciprocity", tape}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("cannot judge these data"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("-> significant at alpha 0.05\n  pair"), std::string::npos) << r.out;
  // Relabelled copy (in the temporary directory, not the repository).
  std::string text = test::Slurp(tape);
  const std::string from = "INV_STERADIAN_COSINE_FACTOR";
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "INV_STERADIAN");
  const std::string relabelled = dir / "relabelled.dat";
  std::ofstream(relabelled) << text;
  r = RunHshfit({"reciprocity", relabelled, "--json"}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j.at("model_test_valid").get<bool>());
  EXPECT_GT(j.at("pair_rel_diff_median").get<double>(), 0.1);  // tens of per cent (2 % as given)
  EXPECT_EQ(j.at("diagnosis").at("evidence"), "pairs");
  EXPECT_TRUE(j.at("diagnosis").at("mixup_found").get<bool>()) << j.at("diagnosis").at("verdict");
  const std::string best = j.at("diagnosis").at("best");
  EXPECT_TRUE(best == "divide-cos-theta-o" || best == "multiply-cos-theta-i") << best;
}

TEST(ReciprocityCli, HalfDiffBasisIsAModelTestChoice) {
  // --basis halfdiff-hsh with its odd-q complement: the 10 % injection is
  // found, the JSON names the family and its sizes at order 4
  // ((N+1) sum_{p<=N} (floor(p/2)+1) = 45 reciprocal, 30 odd-q complement).
  TempDir dir("recip");
  const std::string in = dir / "ct.h5";
  Synth(dir, in, {"--samples", "3000", "--nonreciprocal", "0.1"});
  const auto r = RunHshfit({"reciprocity", in, "--basis", "halfdiff-hsh", "--order", "4", "--json"}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("basis"), "halfdiff-hsh");
  EXPECT_EQ(j.at("n_reciprocal"), 45);
  EXPECT_EQ(j.at("n_complement"), 30);
  EXPECT_LT(j.at("p_value").get<double>(), 1e-6);
  EXPECT_GT(j.at("violation_l2").get<double>(), 0.02);
}

}  // namespace
}  // namespace hshfit
