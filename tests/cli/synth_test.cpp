// Tests of `hshfit synth` (fitter/cli/cmd_synth.cpp): exit statuses, the
// JSON contract (CONVENTIONS 7), the file written, and no output on errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/run_hshfit.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/measurement_file.h"

namespace hshfit {
namespace {

using test::RunHshfit;
using test::TempDir;

TEST(SynthCli, WritesTheAnalyticValuesAndReportsJson) {
  TempDir dir("synth");
  const std::string out = dir / "ct.h5";
  const auto r = RunHshfit({"synth", "-o", out, "--model", "cook-torrance", "--m", "0.25",
                            "--samples", "500", "--sampling", "uniform", "--seed", "3", "--json"},
                           dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // one JSON object on stdout
  EXPECT_EQ(j.at("n_samples"), 500);
  EXPECT_EQ(j.at("model"), "cook-torrance");
  EXPECT_EQ(j.at("sampling"), "uniform");
  EXPECT_EQ(j.at("seed"), 3);
  EXPECT_EQ(j.at("parameters").at("m"), 0.25);
  EXPECT_EQ(j.at("parameters").at("rho_d"), 1 - 0.3753);
  const Measurements m = ReadMeasurements(out);
  ASSERT_EQ(m.size(), 500);
  EXPECT_EQ(m.channels, std::vector<std::string>{"value"});
  EXPECT_EQ(m.quantity, Quantity::kBrdf);
  EXPECT_NE(m.source.find("cook-torrance(m=0.25"), std::string::npos) << m.source;
  EXPECT_EQ(m.sigma.size(), 0);
  // Without noise the file holds the model's values (float64 round trip: exact).
  const auto brdf = MakeAnalyticBrdf("cook-torrance", {{"m", 0.25}});
  EXPECT_EQ(Eigen::VectorXd(m.value.col(0)), brdf->Evaluate(m.x));
}

TEST(SynthCli, SameSeedSameData) {
  TempDir dir("synth");
  auto run = [&](const std::string& name, const std::string& seed) {
    const auto r = RunHshfit({"synth", "-o", dir / name, "--model", "oren-nayar", "--sigma", "0.3",
                              "--sampling", "scattered", "--samples", "200", "--noise", "0.05",
                              "--seed", seed},
                             dir);
    EXPECT_EQ(r.status, 0) << r.err;
    return ReadMeasurements(dir / name);
  };
  const Measurements a = run("a.h5", "8"), b = run("b.h5", "8"), c = run("c.h5", "9");
  EXPECT_EQ(a.value, b.value);
  EXPECT_EQ(a.x.theta_i, b.x.theta_i);
  EXPECT_NE(a.value, c.value);
}

TEST(SynthCli, GonioWithSigmaAndCorruptions) {
  TempDir dir("synth");
  const std::string out = dir / "g.h5";
  const auto r = RunHshfit({"synth", "-o", out, "--sampling", "gonio", "--theta-i-deg", "0,30,60",
                            "--n-theta-o", "6", "--n-phi-o", "8", "--noise", "0.02",
                            "--with-sigma", "--outliers", "0.1", "--nonreciprocal", "0.05",
                            "--json"},
                           dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("n_samples"), 3 * 6 * 8);
  EXPECT_EQ(j.at("n_outliers"), 14);  // round(0.1 * 144)
  EXPECT_GT(j.at("nonreciprocal_scale").get<double>(), 0.0);
  const Measurements m = ReadMeasurements(out);
  ASSERT_EQ(m.sigma.rows(), 144);
  // sigma = noise * |f'| of the noise-free (perturbed) values: relative size
  // exactly 0.02 of a value that is within ~50 % (noise, perturbation) of f.
  const auto f = MakeAnalyticBrdf(BrdfModel::kCookTorrance)->Evaluate(m.x);
  for (Eigen::Index s = 0; s < m.size(); ++s) {
    EXPECT_GT(m.sigma(s, 0), 0.01 * f[s]) << "row " << s;
    EXPECT_LT(m.sigma(s, 0), 0.03 * f[s]) << "row " << s;
  }
}

TEST(SynthCli, CosineMixupKeepsTheBrdfLabel) {
  TempDir dir("synth");
  const std::string out = dir / "mix.h5";
  const auto r = RunHshfit({"synth", "-o", out, "--model", "cook-torrance-aniso", "--samples",
                            "100", "--cosine-mixup"},
                           dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("wrote 100 samples"), std::string::npos) << r.out;
  const Measurements m = ReadMeasurements(out);
  EXPECT_EQ(m.quantity, Quantity::kBrdf);
  const Eigen::VectorXd f = MakeAnalyticBrdf(BrdfModel::kCookTorranceAniso)->Evaluate(m.x);
  EXPECT_EQ(Eigen::VectorXd(m.value.col(0)), (f.array() * m.x.theta_o.array().cos()).matrix());
}

TEST(SynthCli, BadUsageExitsTwo) {
  TempDir dir("synth");
  const std::string out = dir / "x.h5";
  const std::vector<std::vector<std::string>> cases = {
      {"synth", "-o", out, "--bogus"},
      {"synth"},  // -o is required
      {"synth", "-o", out, "--model", "ward"},
      {"synth", "-o", out, "--sampling", "grid"},
      {"synth", "-o", out, "--samples", "ten"},
      {"synth", "-o", out, "--sampling", "gonio", "--samples", "100"},
      {"synth", "-o", out, "--with-sigma"},  // needs --noise > 0
  };
  for (const auto& args : cases) {
    const auto r = RunHshfit(args, dir);
    EXPECT_EQ(r.status, 2) << args.back() << ": " << r.err;
    EXPECT_NE(r.err.find("usage error"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args.back();
  }
}

TEST(SynthCli, BadParameterExitsOneWithAClearMessage) {
  TempDir dir("synth");
  const std::string out = dir / "x.h5";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--m", "0"}, "m must be > 0"},
      {{"--m", "-0.2"}, "m must be > 0"},
      {{"--rho-s", "-0.1"}, "rho_s must be >= 0"},
      {{"--rho-s", "0.8", "--rho-d", "0.5"}, "rho_s + rho_d must be <= 1"},
      {{"--model", "oren-nayar", "--m", "0.3"}, "unknown parameter 'm'"},
      {{"--model", "oren-nayar", "--sigma", "-1"}, "sigma must be in [0, pi/2]"},
      {{"--nonreciprocal", "1"}, "--nonreciprocal must be in [0, 1)"},
      {{"--sampling", "gonio", "--theta-i-deg", "0,95"}, "[0, 90] degrees"},
  };
  for (const auto& [extra, message] : cases) {
    std::vector<std::string> args = {"synth", "-o", out};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = RunHshfit(args, dir);
    EXPECT_EQ(r.status, 1) << message << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(std::filesystem::exists(out)) << message;
  }
  // Values outside an option's range are usage errors (exit 2), caught by
  // CLI11 before any work.
  for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
           {"--samples", "0"}, {"--noise", "-0.1"}, {"--outliers", "1.5"}}) {
    const auto r = RunHshfit({"synth", "-o", out, flag, value}, dir);
    EXPECT_EQ(r.status, 2) << flag << ": " << r.err;
    EXPECT_NE(r.err.find(flag + ": "), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << flag;
  }
}

}  // namespace
}  // namespace hshfit
