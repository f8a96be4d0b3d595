// The half/difference family through the fitter (issue 9, item 4): the
// reference Cook-Torrance computation of docs/HALFDIFF.md at the paper's skin
// means, and the fitter paths (smoothness weights, physical checks, the
// complement fit, BRDF predictions) on halfdiff-hsh.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "hsh/basis.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/error_measures.h"
#include "hshfit/fit.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/regularisation.h"
#include "hshfit/sampling.h"

namespace hshfit {
namespace {

// rel_rms of f at the pairs of `fresh` with theta_i, theta_o <= 80 degrees
// (as `hshfit eval --max-theta-deg 80`).
double RelRms80(const Model& model, const AnalyticBrdf& brdf, const hsh::DirectionPairs& fresh) {
  std::vector<Eigen::Index> keep;
  const double limit = 80 * hsh::kPi / 180;
  for (Eigen::Index s = 0; s < fresh.size(); ++s)
    if (fresh.theta_i[s] <= limit && fresh.theta_o[s] <= limit) keep.push_back(s);
  hsh::DirectionPairs x(static_cast<Eigen::Index>(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) x.set(static_cast<Eigen::Index>(k), fresh.in(keep[k]), fresh.out(keep[k]));
  return MeasureErrors(PredictBrdf(model, x).col(0), brdf.Evaluate(x)).rel_rms;
}

FitOptions CosCosQr(hsh::Family family, int order) {
  FitOptions o;
  o.family = family;
  o.order = order;
  o.target = Target::kBrdfCosCos;
  o.solver.solver = Solver::kQr;
  return o;
}

// The reference computation: 30 000 uniform pairs (seed 1), plain least
// squares on f cos t_i cos t_o, rel_rms of f at fresh pairs (seed 2, 29 400
// drawn, 19 995 within 80 degrees) = tools/halfdiff_study.sh. Measured
// 0.819 % for halfdiff-hsh order 6 (112 coefficients) and 10.2 % for
// isotropic-hsh order 8 (165). Guard: measured + 5 %, room for rounding
// differences across compilers and BLAS (the design condition is 2.4e5, but
// the qr residual does not depend on it), not for regressions; and the
// issue's bound of 1 %.
constexpr double kSkinOrder6RelRms = 0.00819;

TEST(HalfDiffFit, SkinCookTorranceOrderSixBelowOnePercent) {
  const auto ct = MakeAnalyticBrdf("cook-torrance");
  SamplingOptions tr, te;
  tr.count = 30000;
  tr.seed = 1;
  te.count = 29400;
  te.seed = 2;
  Measurements m;
  m.x = Sample(Sampling::kUniform, tr);
  m.value = ct->Evaluate(m.x);
  m.channels = {"value"};
  const hsh::DirectionPairs fresh = Sample(Sampling::kUniform, te);

  FitOptions o = CosCosQr(hsh::Family::kHalfDiffHsh, 6);
  o.physical_checks = true;       // CheckPhysics accepts the family
  o.nonreciprocal_check = true;   // and fits its odd-q complement
  const FitReport hd = Fit(m, o);
  ASSERT_EQ(hd.model.n_coefficients(), 112);
  EXPECT_TRUE(hd.physics_checked);
  EXPECT_GE(hd.nonreciprocal_energy_fraction, 0.0);
  // Cook-Torrance is reciprocal: the complement removes almost nothing (not
  // exactly nothing: random pairs are not swap-symmetric; measured 1.7e-5).
  EXPECT_LT(hd.nonreciprocal_energy_fraction, 1e-4);
  const double e_hd = RelRms80(hd.model, *ct, fresh);

  const FitReport iso = Fit(m, CosCosQr(hsh::Family::kIsotropicHsh, 8));
  const double e_iso = RelRms80(iso.model, *ct, fresh);
  std::printf("rel_rms (theta <= 80 deg): halfdiff-hsh 6 %.4f %%, isotropic-hsh 8 %.4f %%\n", 100 * e_hd,
              100 * e_iso);
  EXPECT_LT(e_hd, kSkinOrder6RelRms * 1.05);
  EXPECT_LT(e_hd, 0.01);
  EXPECT_GT(e_iso, 10 * e_hd);  // measured 12x, with fewer coefficients
}

// Smoothness weights n(n+1) + p(p+1) of (n, 0, p, q): the h and d degrees.
TEST(HalfDiffFit, SmoothnessWeightsUseBothDegrees) {
  const auto b = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 3);
  const Eigen::VectorXd w = PenaltyWeights(b->index(), Regulariser::kSmoothness);
  for (int j = 0; j < b->size(); ++j) {
    const auto& e = b->index()[j];
    EXPECT_EQ(w[j], double(e.n) * (e.n + 1) + double(e.p) * (e.p + 1)) << j;
  }
}

}  // namespace
}  // namespace hshfit
