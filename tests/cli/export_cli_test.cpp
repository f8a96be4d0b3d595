// hshfit export end to end (CONVENTIONS 7-8): the exported C, compiled with
// cc -std=c99, reproduces `hshfit eval` on the same pairs to 1e-12; every
// format reports its JSON keys; bad usage exits 2, bad input 1, with one
// line on stderr and nothing written or overwritten.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "run_hshfit.h"

namespace hshfit {
namespace {

using test::RunHshfit;
using test::TempDir;

class ExportCli : public ::testing::Test {
 protected:
  void SetUp() override {
    data_ = dir_ / "ct.h5";
    model_ = dir_ / "m.h5";
    ASSERT_EQ(RunHshfit({"synth", "-o", data_, "--samples", "3000", "--noise", "0.01", "--seed", "5"}, dir_).status, 0);
    const auto f = RunHshfit({"fit", data_, "-o", model_, "--basis", "halfdiff-hsh", "--order", "4", "-q"}, dir_);
    ASSERT_EQ(f.status, 0) << f.err;
  }
  TempDir dir_{"hshfit-export"};
  std::string data_, model_;
};

std::vector<std::vector<double>> ReadCsvRows(const std::string& path, std::vector<std::string>* header) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) header->push_back(cell);
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::stringstream s(line);
    std::vector<double> row;
    for (std::string cell; std::getline(s, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

int Column(const std::vector<std::string>& header, const std::string& name) {
  for (size_t k = 0; k < header.size(); ++k)
    if (header[k] == name) return static_cast<int>(k);
  ADD_FAILURE() << "no column " << name;
  return 0;
}

TEST_F(ExportCli, ExportedCAgreesWithEval) {
  const std::string c_file = dir_ / "model.c", csv = dir_ / "pred.csv";
  const auto r = RunHshfit({"export", model_, "--format", "c", "-o", c_file, "--json"}, dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("format"), "c");
  EXPECT_EQ(j.at("output"), c_file);
  ASSERT_EQ(RunHshfit({"eval", model_, data_, "-o", csv}, dir_).status, 0);
  std::vector<std::string> header;
  const auto rows = ReadCsvRows(csv, &header);
  ASSERT_EQ(rows.size(), 3000u);
  const int ti = Column(header, "theta_i"), pi = Column(header, "phi_i"), to = Column(header, "theta_o"),
            po = Column(header, "phi_o"), pred = Column(header, "value_pred");
  {
    std::ofstream d(dir_ / "driver.c");
    d << "#include <stdio.h>\n"
         "void hshfit_model_eval(double theta_i, double phi_i, double theta_o, double phi_o, double* out);\n"
         "int main(void) {\n  double a, b, c, e, out[1];\n"
         "  while (scanf(\"%lf,%lf,%lf,%lf\", &a, &b, &c, &e) == 4) {\n"
         "    hshfit_model_eval(a, b, c, e, out);\n    printf(\"%.17g\\n\", out[0]);\n  }\n  return 0;\n}\n";
    std::ofstream in(dir_ / "pairs.txt");
    in.precision(17);
    for (const auto& row : rows) in << row[ti] << "," << row[pi] << "," << row[to] << "," << row[po] << "\n";
  }
  const std::string exe = dir_ / "eval_c";
  ASSERT_EQ(std::system(("cc -std=c99 -Wall -o '" + exe + "' '" + c_file + "' '" + dir_ / "driver.c" + "' -lm").c_str()), 0);
  ASSERT_EQ(std::system(("'" + exe + "' <'" + dir_ / "pairs.txt" + "' >'" + dir_ / "c.txt" + "'").c_str()), 0);
  std::ifstream v(dir_ / "c.txt");
  double worst = 0, scale = 0;
  for (const auto& row : rows) {
    double f = 0;
    ASSERT_TRUE(v >> f);
    worst = std::max(worst, std::abs(f - row[pred]));
    scale = std::max(scale, std::abs(row[pred]));
  }
  // eval's CSV holds 17 digits; the C evaluator agrees with the library to
  // rounding (~1e-15 of the largest |f|): 1e-12 is the contract.
  EXPECT_LE(worst, 1e-12 * scale) << "worst |C - eval| " << worst << " of max |f| " << scale;
}

TEST_F(ExportCli, EveryFormatReportsItsKeys) {
  for (const std::string format : {"merl", "glsl", "csv-grid"}) {
    const std::string out = dir_ / ("out." + format);
    const auto r = RunHshfit({"export", model_, "--format", format, "-o", out, "--json", "--grid-theta", "4"}, dir_);
    ASSERT_EQ(r.status, 0) << format << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("format"), format);
    EXPECT_EQ(j.at("output"), out);
    EXPECT_GT(j.at("n_values").get<long long>(), 0);
    EXPECT_TRUE(std::filesystem::exists(out));
    if (format == "merl") {
      EXPECT_EQ(j.at("n_values").get<long long>(), 3LL * 90 * 90 * 180);
      EXPECT_GE(j.at("n_clamped").get<long long>(), 0);
      EXPECT_GT(j.at("n_below_horizon").get<long long>(), 0);
      EXPECT_EQ(std::filesystem::file_size(out), 12u + 3u * 8u * 90u * 90u * 180u);
    }
  }
}

TEST_F(ExportCli, BadUsageAndBadInputLeaveNothing) {
  const std::string out = dir_ / "keep.c";
  { std::ofstream(out) << "keep"; }
  // Unknown format, missing -o: usage (2).
  auto r = RunHshfit({"export", model_, "--format", "obj", "-o", out}, dir_);
  EXPECT_EQ(r.status, 2) << r.err;
  r = RunHshfit({"export", model_, "--format", "c"}, dir_);
  EXPECT_EQ(r.status, 2) << r.err;
  // A measurement file is not a model: bad input (1), one line naming it.
  r = RunHshfit({"export", data_, "--format", "c", "-o", out}, dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(data_), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(test::Slurp(out), "keep");
  // Missing model file.
  r = RunHshfit({"export", dir_ / "none.h5", "--format", "merl", "-o", dir_ / "x.binary"}, dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "x.binary"));
}

}  // namespace
}  // namespace hshfit
