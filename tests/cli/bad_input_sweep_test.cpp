// The bad-input sweep (issue 14, item 5), kept as one table per kind of
// fault: each case runs `hshfit` and asserts its exit status (1 bad data, 2
// usage), exactly one stderr line that names the file or option and what is
// wrong, no output file created, an existing output untouched, and no
// temporary left behind. Cases that must succeed but warn (data that are
// valid but probably misread) assert exit 0 and one warning line. Test names
// contain "BadInput" so that tools/test.sh runs them under ASan/UBSan too.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hshfit/model.h"
#include "hshfit/model_file.h"
#include "run_hshfit.h"

namespace hshfit::test {
namespace {

namespace fs = std::filesystem;

void Write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string Lines(const std::string& err) { return std::to_string(std::count(err.begin(), err.end(), '\n')); }

// Files every case may use, made once: a small measurement file, a model of
// it, and text inputs. Built by hshfit itself (synth, fit).
class BadInputSweep : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("hshfit_sweep");
    const TempDir& d = *dir_;
    ASSERT_EQ(RunHshfit({"synth", "-o", d / "d.h5", "--samples", "400", "--seed", "3", "--noise", "0.01"}, d).status, 0);
    ASSERT_EQ(RunHshfit({"fit", d / "d.h5", "-o", d / "m.h5", "--order", "2", "--no-checks", "--no-complement"}, d).status,
              0);
    Write(d / "in.csv", "theta_i,phi_i,theta_o,phi_o,v\n0.1,0,0.2,3.0,0.5\n0.4,1,0.3,2.0,0.7\n0.4,1,0.9,5.0,0.9\n");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string P(const std::string& name) { return *dir_ / name; }
  static TempDir* dir_;
};
TempDir* BadInputSweep::dir_ = nullptr;

// A failure case: `setup` writes its inputs into the case directory `c`,
// `args` (with "@" replaced by that directory) run hshfit; the status, the
// stderr substrings, and the output `out` (relative to `c`; "" for none) are
// checked. With `keep`, `out` holds a sentinel before the run that must
// survive it.
struct Failure {
  const char* name;
  std::function<void(const std::string& c)> setup;
  std::vector<std::string> args;
  int status;
  std::vector<std::string> message;
  std::string out;
  bool keep = false;
};

std::vector<std::string> Expand(const std::vector<std::string>& args, const std::string& c,
                                const std::string& shared) {
  std::vector<std::string> out;
  for (std::string a : args) {
    for (size_t p; (p = a.find("@@")) != std::string::npos;) a.replace(p, 2, shared);
    for (size_t p; (p = a.find('@')) != std::string::npos;) a.replace(p, 1, c);
    out.push_back(a);
  }
  return out;
}

// Everything in directory `c` (recursively) with the contents of its
// regular files, for the checks "no input destroyed, no existing output
// touched, no output or temporary created".
std::map<std::string, std::string> Listing(const std::string& c) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(c)) {
    const std::string name = fs::relative(e.path(), c).string();
    if (name == "stdout.txt" || name == "stderr.txt") continue;
    files[name] = fs::is_regular_file(fs::symlink_status(e.path())) ? Slurp(e.path()) : "(" + name + ": not a file)";
  }
  return files;
}

void RunFailure(const Failure& f, const std::string& shared) {
  SCOPED_TRACE(f.name);
  TempDir c("hshfit_case");
  const std::string base = c.path().string();
  if (f.setup) f.setup(base);
  const std::string out = f.out.empty() ? "" : base + "/" + f.out;
  const std::string sentinel = "precious, not to be replaced";
  if (f.keep) Write(out, sentinel);
  const auto before = Listing(base);
  const RunResult r = RunHshfit(Expand(f.args, base, shared), c);
  EXPECT_EQ(r.status, f.status) << r.err;
  EXPECT_EQ(Lines(r.err), "1") << "one stderr line: " << r.err;
  EXPECT_LT(r.err.size(), 600u) << "echoed text is capped: " << r.err.substr(0, 600);
  for (const auto& m : f.message) {
    const std::string want = Expand({m}, base, shared)[0];
    EXPECT_NE(r.err.find(want), std::string::npos) << "wanted '" << want << "' in: " << r.err;
  }
  if (f.keep) EXPECT_TRUE(Slurp(out) == sentinel) << "the existing output was touched";
  const auto after = Listing(base);
  EXPECT_TRUE(after == before) << "files were created, changed or removed (" << before.size() << " before, "
                               << after.size() << " after)";
}

std::string Csv(const std::string& header, const std::vector<std::string>& rows) {
  std::string s = header + "\n";
  for (const auto& r : rows) s += r + "\n";
  return s;
}

void Copy(const std::string& from, const std::string& to) { fs::copy_file(from, to); }

// --- input destroyed, outputs that are not regular files ---------------------------
TEST_F(BadInputSweep, BadInputNeverDestroysAnInputOrReplacesANode) {
  const std::string s = P("");
  const std::vector<Failure> cases = {
      {"convert x.h5 -o x.h5", [&](const std::string& c) { Copy(P("d.h5"), c + "/x.h5"); },
       {"convert", "@/x.h5", "-o", "@/x.h5"}, 1, {"@/x.h5", "is the input file"}, "x.h5", false},
      {"convert in.csv -o in.csv --degrees", [&](const std::string& c) { Copy(P("in.csv"), c + "/in.csv"); },
       {"convert", "@/in.csv", "-o", "@/in.csv", "--degrees"}, 1, {"is the input file"}, "", false},
      {"fit fx/a.h5 -o fx/../fx/a.h5 (other spelling)",
       [&](const std::string& c) { fs::create_directory(c + "/fx"), Copy(P("d.h5"), c + "/fx/a.h5"); },
       {"fit", "@/fx/a.h5", "-o", "@/fx/../fx/./a.h5", "--order", "1"}, 1, {"is the input file"}, "", false},
      {"fit -o a hard link to the input",
       [&](const std::string& c) { Copy(P("d.h5"), c + "/a.h5"), fs::create_hard_link(c + "/a.h5", c + "/b.h5"); },
       {"fit", "@/a.h5", "-o", "@/b.h5", "--order", "1"}, 1, {"@/b.h5", "is the input file"}, "", false},
      {"eval m.h5 d.h5 -o ./m.h5",
       [&](const std::string& c) { Copy(P("m.h5"), c + "/m.h5"); },
       {"eval", "@/m.h5", "@@d.h5", "-o", "@/./m.h5"}, 1, {"is the input file"}, "", false},
      {"eval -o a symlink to the model",
       [&](const std::string& c) { Copy(P("m.h5"), c + "/m.h5"), fs::create_symlink(c + "/m.h5", c + "/p.csv"); },
       {"eval", "@/m.h5", "@@d.h5", "-o", "@/p.csv"}, 1, {"@/p.csv", "is the input file"}, "", false},
      {"basis in.csv -o in.csv", [&](const std::string& c) { Copy(P("in.csv"), c + "/in.csv"); },
       {"basis", "@/in.csv", "-o", "@/in.csv"}, 1, {"is the input file"}, "", false},
      {"fit -o a FIFO", [&](const std::string& c) { ASSERT_EQ(::mkfifo((c + "/fifo").c_str(), 0600), 0); },
       {"fit", "@@d.h5", "-o", "@/fifo", "--order", "1"}, 1, {"@/fifo", "is a FIFO, not a regular file"}, "", false},
      {"convert -o a directory", [&](const std::string& c) { fs::create_directory(c + "/out.h5"); },
       {"convert", "@@in.csv", "-o", "@/out.h5"}, 1, {"@/out.h5", "is a directory"}, "", false},
      {"convert -o a dangling symlink", [&](const std::string& c) { fs::create_symlink(c + "/nowhere", c + "/l.h5"); },
       {"convert", "@@in.csv", "-o", "@/l.h5"}, 1, {"@/l.h5", "does not exist"}, "", false},
  };
  ASSERT_FALSE(cases.empty());
  for (const auto& f : cases) ASSERT_NO_FATAL_FAILURE(RunFailure(f, s)) << f.name;
  // The FIFO is still a FIFO (a rename would have replaced the node).
  TempDir c("hshfit_case");
  ASSERT_EQ(::mkfifo((c / "fifo").c_str(), 0600), 0);
  EXPECT_EQ(RunHshfit({"synth", "-o", c / "fifo", "--samples", "10"}, c).status, 1);
  EXPECT_TRUE(fs::is_fifo(c / "fifo"));
}

TEST_F(BadInputSweep, OutputThroughASymlinkIsWrittenThrough) {
  TempDir c("hshfit_case");
  fs::create_directory(c / "store");
  Write(c / "store/real.h5", "old");
  fs::create_symlink(c / "store/real.h5", c / "link.h5");
  const RunResult r = RunHshfit({"convert", P("in.csv"), "-o", c / "link.h5"}, c);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(c / "link.h5")) << "the link was replaced by a file";
  EXPECT_NE(Slurp(c / "store/real.h5"), "old") << "the link's target was not written";
  EXPECT_EQ(RunHshfit({"info", c / "link.h5", "--json"}, c).status, 0);
  EXPECT_EQ(std::distance(fs::directory_iterator(c / "store"), fs::directory_iterator()), 1) << "temporary left";
}

// --- bad data: exit 1, one line naming the file and place ------------------------
// The memory cases ask for 320 GB to 1 TB, more than any machine this suite
// runs on (a ulimit would also limit the sanitized binary's shadow memory).
TEST_F(BadInputSweep, BadInputDataNamesFileAndPlace) {
  const std::string s = P("");
  const std::string alta_head = "#DIM 3 1\n#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n";
  std::string big(1 << 20, '7');  // a 1 MB "number" (the sweep used 200 MB)
  big[5] = 'x';
  const std::vector<Failure> cases = {
      {"phi = 1e300", [](const std::string& c) { Write(c + "/p.csv", Csv("theta_i,phi_i,theta_o,phi_o,v", {"0.1,1e300,0.2,0,1"})); },
       {"convert", "@/p.csv", "-o", "@/o.h5"}, 1, {"@/p.csv:2", "phi_i = 1e+300 rad is too large"}, "o.h5", true},
      {"duplicated theta_i column",
       [](const std::string& c) { Write(c + "/d.csv", Csv("theta_i,phi_i,theta_o,phi_o,theta_i,v", {"0.1,0,0.2,0,0.3,1"})); },
       {"convert", "@/d.csv", "-o", "@/o.h5"}, 1, {"@/d.csv:1", "'theta_i' appears twice", "columns 1 and 5"}, "o.h5", false},
      {"UTF-8 BOM and a missing column",
       [](const std::string& c) { Write(c + "/b.csv", "\xEF\xBB\xBFtheta_i,phi_i,theta_o,v\n0.1,0,0.2,1\n"); },
       {"convert", "@/b.csv", "-o", "@/o.h5"}, 1, {"@/b.csv", "missing column 'phi_o' (header: theta_i, phi_i"}, "o.h5", false},
      {"MERL header, wrong size",
       [](const std::string& c) {
         std::string b(12 + 800, '\0');
         const std::int32_t dims[3] = {90, 90, 180};
         std::memcpy(b.data(), dims, 12);
         Write(c + "/x.binary", b);
       },
       {"convert", "@/x.binary", "-o", "@/o.h5"}, 1, {"@/x.binary", "MERL header", "812 bytes"}, "o.h5", false},
      {"random bytes named .h5",
       [](const std::string& c) {
         std::string b;
         for (int k = 0; k < 3000; ++k) b += static_cast<char>((k * 7919 + 13) % 256);
         Write(c + "/r.h5", b);
       },
       {"fit", "@/r.h5", "-o", "@/o.h5"}, 1, {"@/r.h5", "binary data", "named like an HDF5 file"}, "o.h5", true},
      {"a directory as input", [](const std::string& c) { fs::create_directory(c + "/dir.csv"); },
       {"convert", "@/dir.csv", "-o", "@/o.h5"}, 1, {"@/dir.csv", "is a directory"}, "o.h5", false},
      {"a 1 MB field is not echoed whole",
       [&](const std::string& c) { Write(c + "/big.csv", "theta_i,phi_i,theta_o,phi_o,v\n0.1,0,0.2,0," + big + "\n"); },
       {"convert", "@/big.csv", "-o", "@/o.h5"}, 1, {"@/big.csv:2", "is not a number", "(1048576 bytes)"}, "o.h5", false},
      {"ALTA unsupported #PARAM_OUT",
       [&](const std::string& c) { Write(c + "/u.dat", alta_head + "#PARAM_OUT RGB_CURVE\n0.1 0.2 0.3 1\n"); },
       {"convert", "@/u.dat", "-o", "@/o.h5"}, 1, {"@/u.dat:4", "#PARAM_OUT RGB_CURVE is not supported"}, "o.h5", false},
      {"ALTA without #DIM and #PARAM_IN", [](const std::string& c) { Write(c + "/n.dat", "#PARAM_OUT INV_STERADIAN\n0.1 0.2 0.3 1\n"); },
       {"convert", "@/n.dat", "-o", "@/o.h5", "--format", "alta"}, 1, {"@/n.dat:2", "before the #DIM and #PARAM_IN"}, "o.h5", false},
      {"MERL with quantity brdf_cos",
       [](const std::string& c) { Write(c + "/z.binary", std::string(12, '\0')); },
       {"convert", "@/z.binary", "-o", "@/o.h5", "--format", "merl", "--quantity", "brdf_cos"}, 1,
       {"@/z.binary", "quantity brdf_cos does not apply"}, "o.h5", false},
      {"1 sample at order 2",
       [](const std::string& c) { Write(c + "/one.csv", Csv("theta_i,phi_i,theta_o,phi_o,v", {"0.1,0,0.2,0,1"})); },
       {"fit", "@/one.csv", "-o", "@/o.h5", "--order", "2"}, 1, {"@/one.csv: "}, "o.h5", true},
      {"--channel nope", nullptr, {"fit", "@@d.h5", "-o", "@/o.h5", "--channel", "nope"}, 1,
       {"@@d.h5: no channel 'nope' (channels: value)"}, "o.h5", false},
      {"--order 100 needs more memory than there is", nullptr, {"fit", "@@d.h5", "-o", "@/o.h5", "--order", "100"}, 1,
       {"@@d.h5: fitting isotropic-hsh order 100 (176851 coefficients", "needs about", "this process may use"}, "o.h5",
       false},
      {"eval --grid 1000 needs more memory than there is", nullptr, {"eval", "@@m.h5", "--grid", "1000", "-o", "@/g.csv"}, 1,
       {"@/g.csv: eval --grid 1000", "needs about"}, "g.csv", false},
      {"synth --samples 2e9 needs more memory than there is", nullptr,
       {"synth", "-o", "@/s.h5", "--samples", "2000000000"}, 1, {"@/s.h5: synth of 2000000000 samples needs about"}, "s.h5",
       false},
      {"--texel on ordinary files", nullptr, {"eval", "@@m.h5", "@@d.h5", "--texel", "5"}, 1,
       {"@@m.h5: --texel 5 needs a texel-models file or a texel set"}, "", false},
      {"values near 1e300",
       [](const std::string& c) {
         std::vector<std::string> rows;
         for (int k = 0; k < 40; ++k)
           rows.push_back(std::to_string(0.02 * k) + ",0," + std::to_string(0.03 * k) + ",1," +
                          std::to_string(1 + 0.01 * k) + "e300");
         Write(c + "/huge.csv", Csv("theta_i,phi_i,theta_o,phi_o,v", rows));
       },
       {"fit", "@/huge.csv", "-o", "@/o.h5", "--order", "1", "--no-checks", "--no-complement"}, 1,
       {"@/huge.csv", "not finite"}, "o.h5", true},
  };
  ASSERT_FALSE(cases.empty());
  for (const auto& f : cases) ASSERT_NO_FATAL_FAILURE(RunFailure(f, s)) << f.name;
}

// A model file like m.h5 with `change` applied (negative variance, huge
// coefficients): eval refuses to print or write NaN/inf.
TEST_F(BadInputSweep, BadInputModelNumbersNeverReachTheOutput) {
  const std::string s = P("");
  auto variant = [&](const std::string& c, const std::function<void(Model&)>& change) {
    Model m = ReadModel(P("m.h5"));
    change(m);
    WriteModel(c + "/v.h5", m);
  };
  const std::vector<Failure> cases = {
      {"negative variance in the covariance",
       [&](const std::string& c) {
         variant(c, [](Model& m) {
           ASSERT_GT(m.covariance.size(), 0);
           m.covariance = -m.covariance;
         });
       },
       {"eval", "@/v.h5", "@@d.h5", "-o", "@/p.csv"}, 1, {"@/v.h5: /model/covariance: diagonal entry 0", "not positive semi-definite"},
       "p.csv", true},
      {"coefficients 1e308",
       [&](const std::string& c) { variant(c, [](Model& m) { m.coefficients.setConstant(1e308); }); },
       {"eval", "@/v.h5", "@@d.h5", "--json"}, 1, {"@/v.h5: the prediction"}, "", false},
  };
  ASSERT_FALSE(cases.empty());
  for (const auto& f : cases) ASSERT_NO_FATAL_FAILURE(RunFailure(f, s)) << f.name;
}

// --- usage errors: exit 2 ---------------------------------------------------------
TEST_F(BadInputSweep, BadInputOptionValuesAreUsageErrors) {
  const std::string s = P("");
  struct Usage {
    std::vector<std::string> args;
    std::string message;  // the option or value named in the message
  };
  const std::vector<std::string> fit = {"fit", "@@d.h5", "-o", "@/o.h5"};
  auto with = [](std::vector<std::string> a, const std::vector<std::string>& more) {
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  const std::vector<Usage> cases = {
      {with(fit, {"--lambda", "-1"}), "--lambda"},
      {with(fit, {"--lambda", "nan"}), "--lambda"},
      {with(fit, {"--folds", "0"}), "--folds"},
      {with(fit, {"--folds", "1"}), "--folds"},
      {with(fit, {"--basis", "foo"}), "foo"},
      {with(fit, {"--solver", "foo"}), "foo"},
      {with(fit, {"--format", "foo"}), "foo"},
      {with(fit, {"--quantity", "foo"}), "foo"},
      {with(fit, {"--rcond", "0"}), "--rcond"},
      {with(fit, {"--families", "isotropic-hsh,foo", "--auto"}), "foo"},
      {with(fit, {"--loss", "huber"}), "robust loss needs a Ceres solver"},
      {with(fit, {"--seed", "-1"}), "--seed"},
      {with(fit, {"--target", "foo"}), "foo"},
      {with(fit, {"--fold-kind", "foo"}), "foo"},
      {{"synth", "-o", "@/o.h5", "--samples", "0"}, "--samples"},
      {{"synth", "-o", "@/o.h5", "--samples", "-5"}, "--samples"},
      {{"synth", "-o", "@/o.h5", "--noise", "-1"}, "--noise"},
      {{"synth", "-o", "@/o.h5", "--seed", "-1"}, "--seed"},
      {{"reciprocity", "@@d.h5", "--tolerance-deg", "-1"}, "--tolerance-deg"},
      {{"reciprocity", "@@d.h5", "--alpha", "2"}, "--alpha"},
      {{"basis", "@@in.csv", "--part", "foo"}, "foo"},
      {{"convert", "@@in.csv", "-o", "@/o.h5", "--format", "xls"}, "xls"},
      {{"frobnicate", "@@d.h5"}, "unknown subcommand 'frobnicate' (subcommands: synth, convert"},
  };
  for (const auto& u : cases) {
    std::string name;
    for (const auto& a : u.args) name += a + " ";
    ASSERT_NO_FATAL_FAILURE(
        RunFailure({name.c_str(), nullptr, u.args, 2, {"hshfit: usage error: ", u.message}, "o.h5", true}, s))
        << name;
  }
}

// --- valid but probably misread: exit 0 and one warning line ----------------------
TEST_F(BadInputSweep, BadInputThatImportsWarnsOnce) {
  struct Warned {
    const char* name;
    std::string file, text;
    std::vector<std::string> args;  // after "convert FILE -o OUT.h5"
    std::string warning;
  };
  const std::string h = "theta_i,phi_i,theta_o,phi_o,v";
  const std::vector<Warned> cases = {
      {"radians given --degrees", "r.csv", Csv(h, {"0.1,0,0.2,3.0,0.5", "1.2,1,0.3,2.0,0.7"}), {"--degrees"},
       "look like radians"},
      {"phi in degrees, theta in radians", "p.csv", Csv(h, {"0.1,0,0.2,180,0.5", "1.2,90,0.3,270,0.7"}), {},
       "look like degrees"},
      {"every CSV value negative", "n.csv", Csv(h, {"0.1,0,0.2,3.0,-0.5", "1.2,1,0.3,2.0,-0.7"}), {},
       "every value of channel 'v' is negative"},
      {"every PTFE value negative", "n.ptfe.csv",
       "lambda,thetai,phi,thetar,phir,f_r11\n0.532,10,0,20,180,-0.3\n0.532,30,0,40,180,-0.2\n", {},
       "every value of channel '532nm' is negative"},
      {"every ALTA value negative", "n.dat",
       "#DIM 3 1\n#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n#PARAM_OUT INV_STERADIAN\n0.1 0.2 0.3 -1\n0.4 0.2 0.1 -2\n", {},
       "every value of channel 'value' is negative"},
      {"ALTA without #PARAM_OUT", "a.dat", "#DIM 3 1\n#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n0.1 0.2 0.3 1\n0.4 0.2 0.1 2\n",
       {}, "no #PARAM_OUT line: the values are assumed to be the BRDF"},
  };
  for (const auto& w : cases) {
    SCOPED_TRACE(w.name);
    TempDir c("hshfit_case");
    Write(c / w.file, w.text);
    std::vector<std::string> args = {"convert", c / w.file, "-o", c / "o.h5"};
    args.insert(args.end(), w.args.begin(), w.args.end());
    const RunResult r = RunHshfit(args, c);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(Lines(r.err), "1") << r.err;
    EXPECT_EQ(r.err.rfind("hshfit: warning: " + (c / w.file) + ": ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(w.warning), std::string::npos) << r.err;
  }
  // eval compares a model channel with a data channel of another name.
  TempDir c("hshfit_case");
  Write(c / "R.csv", Csv("theta_i,phi_i,theta_o,phi_o,R", {"0.1,0,0.2,3.0,0.5", "0.4,1,0.3,2.0,0.7"}));
  const RunResult e = RunHshfit({"eval", P("m.h5"), c / "R.csv", "--json"}, c);
  EXPECT_EQ(e.status, 0) << e.err;
  EXPECT_NE(e.err.find("hshfit: warning: " + (c / "R.csv") + ": comparing the model's only channel 'value' with the "
                                                              "data's only channel 'R'"),
            std::string::npos)
      << e.err;
}

// --- what used to be refused or misread, now read --------------------------------
TEST_F(BadInputSweep, BadInputLookalikesThatAreValidAreRead) {
  TempDir c("hshfit_case");
  // ALTA without #PARAM_OUT: --quantity says what the values are, and the
  // file's source records it; brdf_cos values are divided by cos theta_v.
  Write(c / "a.dat", "#DIM 3 1\n#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n0.1 0.5 0 1\n0.4 0 0.3 2\n");
  RunResult r = RunHshfit({"convert", c / "a.dat", "-o", c / "cos.csv", "--quantity", "brdf_cos"}, c);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "told, so no warning: " << r.err;
  const std::string text = Slurp(c / "cos.csv");
  const double first = std::stod(text.substr(text.rfind(',', text.find('\n', text.find('\n') + 1)) + 1));
  EXPECT_NEAR(first, 1 / std::cos(0.5), 1e-15);  // 1 / cos(0.5) to ~1 ulp: one division
  r = RunHshfit({"info", c / "a.dat", "--json"}, c);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(nlohmann::json::parse(r.out)["source"].get<std::string>().find("assumed to be the BRDF"), std::string::npos);
  r = RunHshfit({"info", c / "a.dat", "--json", "--quantity", "brdf"}, c);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(nlohmann::json::parse(r.out)["source"].get<std::string>().find("values are brdf (INV_STERADIAN) as given"),
            std::string::npos);
  // The other subcommands that import take --quantity too.
  EXPECT_EQ(RunHshfit({"fit", c / "a.dat", "-o", c / "m.h5", "--order", "0", "--quantity", "brdf"}, c).status, 0);
  // ALTA without #DIM: detected and read, sizes from #PARAM_IN and the row.
  Write(c / "nodim.dat", "#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n#PARAM_OUT INV_STERADIAN\n0.1 0.5 0 1 2 3\n");
  r = RunHshfit({"convert", c / "nodim.dat", "-o", c / "nd.h5", "--json"}, c);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["input_format"], "alta");
  EXPECT_EQ(nlohmann::json::parse(r.out)["channels"], nlohmann::json({"R", "G", "B"}));
  // A UTF-8 byte order mark before the header.
  Write(c / "bom.csv", "\xEF\xBB\xBFtheta_i,phi_i,theta_o,phi_o,v\n0.1,0,0.2,0,1\n");
  r = RunHshfit({"convert", c / "bom.csv", "-o", c / "bom.h5", "--json"}, c);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["channels"], nlohmann::json({"v"}));
}

// Outside the BadInputSweep suite, so that the ASan job skips it (a
// sanitized parse of 16 MB is slow and adds nothing the small cases miss).
TEST(CsvHeaderScale, MillionColumnsReadInLinearTime) {
  TempDir c("hshfit_case");
  // A CSV header of a million columns and two rows: read in linear time (the
  // quadratic header parse never finished); ctest's timeout guards a hang.
  {
    std::ofstream f(c / "wide.csv");
    f << "theta_i,phi_i,theta_o,phi_o";
    for (int k = 0; k < 1000000; ++k) f << ",c" << k;
    for (int row = 0; row < 2; ++row) {
      f << "\n0.1,0,0.2,0";
      for (int k = 0; k < 1000000; ++k) f << ",1";
    }
    f << "\n";
  }
  const RunResult r = RunHshfit({"info", c / "wide.csv", "--json"}, c);
  EXPECT_EQ(r.status, 0) << r.err.substr(0, 300);
  if (r.status == 0) {
    EXPECT_EQ(nlohmann::json::parse(r.out)["channels"].size(), 1000000u);
  }
}

}  // namespace
}  // namespace hshfit::test
