// Known-answer fit through the installed library: measurements made from
// chosen isotropic-hsh coefficients are fitted back and predicted.
#include <cmath>
#include <cstdio>
#include <random>

#include "hsh/basis.h"
#include "hshfit/fit.h"
#include "hshfit/model_evaluation.h"

int main() {
  const int order = 3;
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, order);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int S = 400;
  hshfit::Measurements m;
  m.x.resize(S);
  for (int s = 0; s < S; ++s)
    m.x.set(s, {std::acos(u(rng)), 2 * M_PI * u(rng)}, {std::acos(u(rng)), 2 * M_PI * u(rng)});
  Eigen::VectorXd c(basis->size());
  for (int j = 0; j < c.size(); ++j) c[j] = 1.0 / (1 + j);
  m.value = basis->Evaluate(m.x) * c;
  m.channels = {"y"};

  hshfit::FitOptions options;
  options.family = hsh::Family::kIsotropicHsh;
  options.order = order;
  options.solver.solver = hshfit::Solver::kLlt;
  options.physical_checks = false;
  const hshfit::FitReport report = hshfit::Fit(m, options);
  // Exact data, a well-conditioned 20-column fit: ~1e-14 reached; 1e-9 leaves
  // room for any BLAS kernel's rounding.
  const double coef_err = (report.model.coefficients.col(0) - c).cwiseAbs().maxCoeff();
  const Eigen::MatrixXd f = hshfit::PredictBrdf(report.model, m.x);
  const double pred_err = (f - m.value).cwiseAbs().maxCoeff();
  std::printf("consumer_core: %d coefficients, max coefficient error %.3g, max prediction error %.3g\n",
              report.model.n_coefficients(), coef_err, pred_err);
  return coef_err < 1e-9 && pred_err < 1e-9 ? 0 : 1;
}
