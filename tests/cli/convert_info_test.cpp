// End-to-end tests of `hshfit convert` and `hshfit info`: exit statuses,
// stderr messages, JSON output, and atomic outputs on failure.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hshfit/model_file.h"

namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;
  std::string out, err;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class ConvertInfo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hshfit_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
            "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& f) const { return (dir_ / f).string(); }
  void Write(const std::string& f, const std::string& text) const {
    std::ofstream(Path(f), std::ios::binary) << text;
  }
  // Runs hshfit with `args` (already shell-quoted where needed).
  Result Run(const std::string& args) const {
    const std::string err = Path("stderr.txt");
    const std::string cmd = std::string("'") + HSHFIT_BINARY + "' " + args + " 2>'" + err + "'";
    Result r;
    FILE* p = popen(cmd.c_str(), "r");
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int status = pclose(p);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.err = Slurp(err);
    fs::remove(err);
    return r;
  }
  int Entries() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir_)) (void)e, ++n;
    return n;
  }
  fs::path dir_;
};

const char* kCsv =
    "theta_i,phi_i,theta_o,phi_o,R,G\n"
    "0.1,0,0.2,3.0,0.5,0.6\n"
    "0.4,1,0.3,2.0,0.7,0.8\n"
    "0.4,1,0.9,5.0,0.9,1.0\n";

TEST_F(ConvertInfo, ConvertCsvToHdf5AndDescribeIt) {
  Write("in.csv", kCsv);
  const Result c = Run("convert '" + Path("in.csv") + "' -o '" + Path("m.h5") + "' --json");
  ASSERT_EQ(c.status, 0) << c.err;
  const auto j = nlohmann::json::parse(c.out);
  EXPECT_EQ(j["n_samples"], 3);
  EXPECT_EQ(j["channels"], nlohmann::json({"R", "G"}));
  EXPECT_EQ(j["input_format"], "csv");
  const Result i = Run("info '" + Path("m.h5") + "' --json");
  ASSERT_EQ(i.status, 0) << i.err;
  const auto k = nlohmann::json::parse(i.out);
  EXPECT_EQ(k["kind"], "measurements");
  EXPECT_EQ(k["n_samples"], 3);
  EXPECT_EQ(k["n_incidences"], 2);
  EXPECT_EQ(k["quantity"], "brdf");
  EXPECT_DOUBLE_EQ(k["theta_o_range"][1].get<double>(), 0.9);
  const Result human = Run("info '" + Path("m.h5") + "'");
  EXPECT_EQ(human.status, 0);
  EXPECT_NE(human.out.find("3 samples"), std::string::npos) << human.out;
  // Back to CSV, decided by the extension.
  const Result back = Run("convert '" + Path("m.h5") + "' -o '" + Path("back.csv") + "' --json");
  ASSERT_EQ(back.status, 0) << back.err;
  EXPECT_EQ(nlohmann::json::parse(back.out)["output_format"], "csv");
  EXPECT_EQ(Slurp(Path("back.csv")).rfind("theta_i,phi_i,theta_o,phi_o,R,G\n", 0), 0u);
}

TEST_F(ConvertInfo, DegreesFlag) {
  Write("deg.csv", "theta_i,phi_i,theta_o,phi_o,v\n30,0,60,180,1\n");
  const Result bad = Run("convert '" + Path("deg.csv") + "' -o '" + Path("m.h5") + "'");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("--degrees"), std::string::npos) << bad.err;
  const Result ok = Run("convert '" + Path("deg.csv") + "' -o '" + Path("m.h5") + "' --degrees --json");
  EXPECT_EQ(ok.status, 0) << ok.err;
}

TEST_F(ConvertInfo, FailureLeavesNoOutputAndKeepsAnExistingOne) {
  Write("bad.csv", "theta_i,phi_i,theta_o,phi_o,v\n0,0,0,0,1\n0,0,2.0,0,1\n");
  const Result r = Run("convert '" + Path("bad.csv") + "' -o '" + Path("out.h5") + "'");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.rfind("hshfit: error: " + Path("bad.csv") + ":3: theta_o = 2 rad", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_FALSE(fs::exists(Path("out.h5")));
  Write("out.h5", "precious");
  EXPECT_EQ(Run("convert '" + Path("bad.csv") + "' -o '" + Path("out.h5") + "'").status, 1);
  EXPECT_EQ(Slurp(Path("out.h5")), "precious");
  EXPECT_EQ(Entries(), 2);  // bad.csv and out.h5: no temporary left
}

TEST_F(ConvertInfo, BadUsageAndBadFiles) {
  Write("in.csv", kCsv);
  EXPECT_EQ(Run("convert '" + Path("in.csv") + "'").status, 2);  // -o is required
  const Result fmt = Run("convert '" + Path("in.csv") + "' -o '" + Path("m.h5") + "' --format xls");
  EXPECT_EQ(fmt.status, 2);  // a bad option value is a usage error (CONVENTIONS 7)
  EXPECT_NE(fmt.err.find("xls"), std::string::npos) << fmt.err;
  const Result missing = Run("info '" + Path("none.h5") + "'");
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.err.find("cannot open"), std::string::npos) << missing.err;
  ASSERT_EQ(Run("convert '" + Path("in.csv") + "' -o '" + Path("m.h5") + "'").status, 0);
  const std::string bytes = Slurp(Path("m.h5"));
  Write("trunc.h5", bytes.substr(0, bytes.size() / 3));
  const Result t = Run("info '" + Path("trunc.h5") + "' --json");
  EXPECT_EQ(t.status, 1);
  EXPECT_NE(t.err.find("trunc.h5"), std::string::npos) << t.err;
  EXPECT_EQ(t.err.find("HDF5-DIAG"), std::string::npos) << "HDF5 stack dump: " << t.err;
}

TEST_F(ConvertInfo, InfoOnAModelFile) {
  hshfit::Model m;
  m.family = hsh::Family::kZernikeIso;
  m.order = 2;
  m.index = hsh::MakeBasis(m.family, m.order)->index();
  m.coefficients = Eigen::MatrixXd::Ones(m.n_coefficients(), 1);
  m.channels = {"532nm"};
  m.solver = "qr";
  m.lambda = 0.5;
  m.numbers["train_rms"] = 0.25;
  hshfit::WriteModel(Path("model.h5"), m);
  const Result r = Run("info '" + Path("model.h5") + "' --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["kind"], "model");
  EXPECT_EQ(j["n_coefficients"], m.n_coefficients());
  EXPECT_EQ(j["basis"], "zernike-iso");
  EXPECT_EQ(j["order"], 2);
  EXPECT_EQ(j["target"], "brdf");
  EXPECT_EQ(j["lambda"], 0.5);
  EXPECT_EQ(j["stats"]["train_rms"], 0.25);
}

TEST_F(ConvertInfo, SharedDataSets) {
  const std::string ptfe = std::string(HSH_SHARED_DATA) + "/ptfe-nist/PTFE.data.csv";
  const std::string alta = std::string(HSH_SHARED_DATA) + "/alta-retro/retro-3M-jaune.dat";
  if (!fs::exists(ptfe) || !fs::exists(alta)) GTEST_SKIP() << "shared data absent: " << HSH_SHARED_DATA;
  const Result p = Run("convert '" + ptfe + "' -o '" + Path("ptfe.h5") + "' --json");
  ASSERT_EQ(p.status, 0) << p.err;
  const auto pj = nlohmann::json::parse(p.out);
  EXPECT_EQ(pj["n_samples"], 1824);
  EXPECT_EQ(pj["channels"], nlohmann::json({"351nm", "532nm", "633nm", "1064nm"}));
  const Result a = Run("convert '" + alta + "' -o '" + Path("alta.h5") + "' --json");
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_EQ(nlohmann::json::parse(a.out)["n_samples"], 7311);
  EXPECT_NE(a.err.find("hshfit: note:"), std::string::npos);  // the skipped rim rows
  const Result i = Run("info '" + Path("alta.h5") + "' --json");
  EXPECT_EQ(nlohmann::json::parse(i.out)["n_incidences"], 3);
}

}  // namespace
