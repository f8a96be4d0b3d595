// The C99 and GLSL exports (export_source.cpp): the C file compiled with
// `cc -std=c99 -Wall -Wextra -pedantic -Werror` and run agrees with
// PredictBrdf (what `hshfit eval` reports) for every basis family, a pruned
// model, a brdf-coscos and a brdf-coscos-soft model; the GLSL file passes
// glslangValidator.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "export_test_util.h"
#include "fit_test_util.h"
#include "hsh/family.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/model_export.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

using testing::ChosenModel;
using testing::ScratchDir;

int Shell(const std::string& cmd) {
  const int raw = std::system(cmd.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// Directions: uniform pairs plus the edges (normal, horizon, u_i = u_o, mirror).
hsh::DirectionPairs TestPairs() {
  hsh::DirectionPairs r = testing::UniformPairs(300, 11);
  const std::vector<std::array<double, 4>> edges = {
      {0, 0, 0, 0}, {hsh::kPi / 2, 0, hsh::kPi / 2, hsh::kPi}, {0.7, 1.1, 0.7, 1.1},
      {0.4, 0.3, 0.4, 0.3 + hsh::kPi}, {hsh::kPi / 2, 2.0, 0.1, 5.0}, {0.2, 6.0, 0.9, 0.1}};
  const Eigen::Index n = r.size();
  hsh::DirectionPairs x(n + static_cast<Eigen::Index>(edges.size()));
  x.theta_i << r.theta_i, Eigen::VectorXd::Zero(edges.size());
  x.phi_i << r.phi_i, Eigen::VectorXd::Zero(edges.size());
  x.theta_o << r.theta_o, Eigen::VectorXd::Zero(edges.size());
  x.phi_o << r.phi_o, Eigen::VectorXd::Zero(edges.size());
  for (size_t e = 0; e < edges.size(); ++e)
    x.set(n + static_cast<Eigen::Index>(e), {edges[e][0], edges[e][1]}, {edges[e][2], edges[e][3]});
  return x;
}

// Compiles `model`'s C export with a driver that prints hshfit_model_eval at
// `x`, runs it and returns its values (S x C).
Eigen::MatrixXd RunExportedC(const Model& model, const hsh::DirectionPairs& x, const ScratchDir& dir) {
  {
    std::ofstream(dir / "model.c") << ModelSourceC(model, "export_source_test");
    std::ofstream d(dir / "driver.c");
    d << "#include <stdio.h>\n"
         "void hshfit_model_eval(double theta_i, double phi_i, double theta_o, double phi_o, double* out);\n"
         "int main(void) {\n  double a, b, c, e, out["
      << model.n_channels() << "];\n  int k;\n"
         "  while (scanf(\"%lf %lf %lf %lf\", &a, &b, &c, &e) == 4) {\n"
         "    hshfit_model_eval(a, b, c, e, out);\n"
         "    for (k = 0; k < " << model.n_channels() << "; ++k) printf(\"%.17g \", out[k]);\n"
         "    printf(\"\\n\");\n  }\n  return 0;\n}\n";
    std::ofstream in(dir / "pairs.txt");
    in.precision(17);
    for (Eigen::Index s = 0; s < x.size(); ++s)
      in << x.theta_i[s] << " " << x.phi_i[s] << " " << x.theta_o[s] << " " << x.phi_o[s] << "\n";
  }
  const std::string cc = "cc -std=c99 -Wall -Wextra -pedantic -Werror -O2 -o '" + dir / "eval" + "' '" +
                         dir / "model.c" + "' '" + dir / "driver.c" + "' -lm 2>'" + dir / "cc.txt" + "'";
  EXPECT_EQ(Shell(cc), 0) << testing::ReadBytes(dir / "cc.txt");
  EXPECT_EQ(Shell("'" + dir / "eval" + "' <'" + dir / "pairs.txt" + "' >'" + dir / "values.txt" + "'"), 0);
  std::ifstream v(dir / "values.txt");
  Eigen::MatrixXd f(x.size(), model.n_channels());
  for (Eigen::Index s = 0; s < x.size(); ++s)
    for (int c = 0; c < model.n_channels(); ++c)
      if (!(v >> f(s, c))) ADD_FAILURE() << "exported C printed too few values (row " << s << ")";
  return f;
}

// The exported evaluator runs the same recurrences as libhsh in a different
// order of operations (cos(m phi) directly instead of the Chebyshev
// recurrence, sqrt instead of hypot): agreement to rounding, ~1e-15 of the
// largest |f| for these orders; 1e-12 is the contract (CONVENTIONS 8).
constexpr double kSourceTol = 1e-12;

void ExpectCMatches(const Model& model, const std::string& label) {
  ScratchDir dir;
  const hsh::DirectionPairs x = TestPairs();
  const Eigen::MatrixXd expected = PredictBrdf(model, x);
  const Eigen::MatrixXd got = RunExportedC(model, x, dir);
  const double scale = expected.cwiseAbs().maxCoeff();
  Eigen::Index row = 0, col = 0;
  const double err = (got - expected).cwiseAbs().maxCoeff(&row, &col);
  EXPECT_LE(err, kSourceTol * scale) << label << ": worst at (" << x.theta_i[row] << ", " << x.phi_i[row] << ", "
                                     << x.theta_o[row] << ", " << x.phi_o[row] << ") channel " << col << ": C "
                                     << got(row, col) << " vs PredictBrdf " << expected(row, col);
}

struct FamilyCase {
  hsh::Family family;
  int order;
};

class ExportSourceFamily : public ::testing::TestWithParam<FamilyCase> {};

TEST_P(ExportSourceFamily, CompiledCMatchesPredictBrdf) {
  const auto [family, order] = GetParam();
  ASSERT_NO_FATAL_FAILURE(
      ExpectCMatches(ChosenModel(family, order, 2, 5), hsh::ToString(family) + " order " + std::to_string(order)));
}

INSTANTIATE_TEST_SUITE_P(
    AllFamilies, ExportSourceFamily,
    ::testing::Values(FamilyCase{hsh::Family::kIsotropicHsh, 0}, FamilyCase{hsh::Family::kIsotropicHsh, 6},
                      FamilyCase{hsh::Family::kHelmholtzHsh, 3}, FamilyCase{hsh::Family::kZernikeIso, 7},
                      FamilyCase{hsh::Family::kZernikeAniso, 4}, FamilyCase{hsh::Family::kHalfDiffHsh, 5},
                      FamilyCase{hsh::Family::kHalfDiffHshAniso, 3}),
    [](const ::testing::TestParamInfo<FamilyCase>& info) {
      std::string name = hsh::ToString(info.param.family) + "_" + std::to_string(info.param.order);
      for (char& c : name)
        if (c == '-') c = '_';
      return name;
    });

TEST(ExportSource, CoscosTargetAndPrunedModelMatch) {
  Model coscos = ChosenModel(hsh::Family::kIsotropicHsh, 4, 1, 8, Target::kBrdfCosCos);
  ASSERT_NO_FATAL_FAILURE(ExpectCMatches(coscos, "brdf-coscos"));
  Model soft = ChosenModel(hsh::Family::kHalfDiffHsh, 4, 1, 8, Target::kBrdfCosCosSoft);
  ASSERT_NO_FATAL_FAILURE(ExpectCMatches(soft, "brdf-coscos-soft"));
  // A pruned model: every third function, in basis order.
  Model pruned = ChosenModel(hsh::Family::kHalfDiffHsh, 4, 3, 9);
  std::vector<hsh::BasisIndex> index;
  std::vector<int> rows;
  for (int j = 0; j < pruned.n_coefficients(); j += 3) {
    index.push_back(pruned.index[j]);
    rows.push_back(j);
  }
  Eigen::MatrixXd c(static_cast<Eigen::Index>(rows.size()), 3);
  for (size_t k = 0; k < rows.size(); ++k) c.row(static_cast<Eigen::Index>(k)) = pruned.coefficients.row(rows[k]);
  pruned.index = index;
  pruned.coefficients = c;
  ASSERT_NO_FATAL_FAILURE(ExpectCMatches(pruned, "pruned halfdiff-hsh"));
}

TEST(ExportSource, RefusesModelsItCannotExport) {
  Model m = ChosenModel(hsh::Family::kIsotropicHsh, 2, 1, 3);
  EXPECT_NE(ModelSourceC(m).find("#include <math.h>"), std::string::npos);  // the valid model exports
  m.coefficients(1, 0) = std::nan("");
  testing::ExpectError([&] { ModelSourceC(m); }, {"non-finite"});
  Model bad = ChosenModel(hsh::Family::kIsotropicHsh, 2, 1, 3);
  bad.index[1] = {1, -1, 1, -1};  // not an isotropic function
  testing::ExpectError([&] { ModelSourceGlsl(bad); }, {"not a function"});
}

TEST(ExportSource, GlslPassesGlslangValidator) {
  if (Shell("command -v glslangValidator >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "glslangValidator not installed (Debian glslang-tools; tools/setup.sh installs it)";
  for (const FamilyCase fc : {FamilyCase{hsh::Family::kIsotropicHsh, 4}, FamilyCase{hsh::Family::kHelmholtzHsh, 2},
                              FamilyCase{hsh::Family::kZernikeIso, 4}, FamilyCase{hsh::Family::kZernikeAniso, 2},
                              FamilyCase{hsh::Family::kHalfDiffHsh, 3}, FamilyCase{hsh::Family::kHalfDiffHshAniso, 2}}) {
    for (const Target target : {Target::kBrdf, Target::kBrdfCosCos, Target::kBrdfCosCosSoft}) {
      ScratchDir dir;
      const Model model = ChosenModel(fc.family, fc.order, 3, 4, target);
      std::ofstream f(dir / "shader.frag");
      f << "#version 450\n" << ModelSourceGlsl(model, "export_source_test")
        << "layout(location = 0) out vec4 color;\n"
           "void main() {\n  float r[HSHFIT_C];\n"
           "  hshfit_model_eval(0.3, 0.1, 0.5, 2.0, r);\n  color = vec4(r[0], r[1], r[2], 1.0);\n}\n";
      f.close();
      const std::string log = dir / "glslang.txt";
      EXPECT_EQ(Shell("glslangValidator '" + dir / "shader.frag" + "' >'" + log + "' 2>&1"), 0)
          << hsh::ToString(fc.family) << " " << ToString(target) << ":\n" << testing::ReadBytes(log);
      // A shader that calls it wrongly must fail (the validator really checks).
      std::ofstream g(dir / "wrong.frag");
      g << "#version 450\n" << ModelSourceGlsl(model) << "void main() { float r[HSHFIT_C + 1];\n"
        << "  hshfit_model_eval(0.3, 0.1, 0.5, 2.0, r); }\n";
      g.close();
      EXPECT_NE(Shell("glslangValidator '" + dir / "wrong.frag" + "' >/dev/null 2>&1"), 0);
    }
  }
}

}  // namespace
}  // namespace hshfit
