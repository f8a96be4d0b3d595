// Tests of `hshfit reciprocity` (fitter/cli/cmd_reciprocity.cpp): the JSON
// contract (CONVENTIONS 7), the no-pairs case, the human summary, exit
// statuses on bad input.
#include <gtest/gtest.h>

#include <algorithm>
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

}  // namespace
}  // namespace hshfit
