// The half/difference families through the fitter (issue 9, items 2 and 4):
// the reference Cook-Torrance computation of docs/HALFDIFF.md at the paper's
// skin means, and the fitter paths (smoothness weights, physical checks, the
// complement fit, BRDF predictions) on halfdiff-hsh; the anisotropic
// Cook-Torrance comparison and the isotropic subspace on halfdiff-hsh-aniso.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "hsh/basis.h"
#include "hsh/error.h"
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

// The reference computation's set-up (issue 9): exact values at uniform
// pairs (training seed 1; fresh pairs seed 2).
hsh::DirectionPairs UniformPairs(int count, std::uint64_t seed) {
  SamplingOptions so;
  so.count = count;
  so.seed = seed;
  return Sample(Sampling::kUniform, so);
}

Measurements UniformSamples(const AnalyticBrdf& brdf, int count, std::uint64_t seed) {
  Measurements m;
  m.x = UniformPairs(count, seed);
  m.value = brdf.Evaluate(m.x);
  m.channels = {"value"};
  return m;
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
  const Measurements m = UniformSamples(*ct, 30000, 1);
  const hsh::DirectionPairs fresh = UniformPairs(29400, 2);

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

// The theta_h warp (issue 17) reaches the fit and the model: data made from
// chosen coefficients of the warped basis are recovered by a fit with the
// same warp, which the model records and its predictions use, and are not
// in the span of the unwarped family.
TEST(HalfDiffFit, WarpReachesTheFitAndTheModel) {
  const double gamma = 0.5;
  const auto warped = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 4, hsh::Part::kReciprocal, gamma);
  const Eigen::VectorXd c = Eigen::VectorXd::LinSpaced(warped->size(), 1.0, -0.5);
  Measurements m;
  m.x = UniformPairs(3000, 5);
  m.value = warped->Evaluate(m.x) * c;
  m.channels = {"value"};
  FitOptions o;
  o.family = hsh::Family::kHalfDiffHsh;
  o.order = 4;
  o.theta_h_warp = gamma;
  o.physical_checks = false;
  const FitReport r = Fit(m, o);
  EXPECT_EQ(r.model.theta_h_warp, gamma);
  // Exact data: ~eps times the design condition (~3e3 at order 4); measured ~1e-13.
  EXPECT_LE((r.model.coefficients.col(0) - c).cwiseAbs().maxCoeff(), 1e-9);
  const hsh::DirectionPairs fresh = UniformPairs(500, 6);
  const Eigen::VectorXd want = warped->Evaluate(fresh) * c;
  EXPECT_LE((PredictBrdf(r.model, fresh).col(0) - want).cwiseAbs().maxCoeff(), 1e-9 * want.cwiseAbs().maxCoeff());
  o.theta_h_warp = 1.0;
  const FitReport plain = Fit(m, o);
  EXPECT_GT(plain.residual_energy_fraction, 1e-4) << "the warped functions are not in the unwarped span";
  EXPECT_THROW(
      [&] {
        FitOptions bad = o;
        bad.family = hsh::Family::kIsotropicHsh;
        bad.theta_h_warp = gamma;
        Fit(m, bad);
      }(),
      hsh::Error);
}

// Issue 17: the sharp lobe (rho_s 0.458, m 0.125) in the reference set-up
// (as SkinCookTorranceOrderSixBelowOnePercent; tools/halfdiff_study.sh),
// halfdiff-hsh order 6 (112 coefficients) with and without the warp. The
// issue's independent probe: 18.4 % unwarped, 4.05 % with gamma = 1/2;
// measured here 20.6 % and 4.31 % (4.8x). Guards: the warp gains at least
// 4x (the probe's 4.5x, less a margin for the rounding differences across
// compilers and BLAS that the 2.4e5 design condition allows, not for
// regressions), and the warped rel_rms stays below 5 % (measured + 16 %).
TEST(HalfDiffFit, WarpResolvesTheSharpLobe) {
  BrdfParameters p;
  p["rho_s"] = 0.458;
  p["m"] = 0.125;
  const auto ct = MakeAnalyticBrdf("cook-torrance", p);
  const Measurements m = UniformSamples(*ct, 30000, 1);
  const hsh::DirectionPairs fresh = UniformPairs(29400, 2);
  FitOptions o = CosCosQr(hsh::Family::kHalfDiffHsh, 6);
  o.physical_checks = false;
  o.nonreciprocal_check = false;
  o.covariance = false;
  const double e_plain = RelRms80(Fit(m, o).model, *ct, fresh);
  o.theta_h_warp = 0.5;
  const double e_warp = RelRms80(Fit(m, o).model, *ct, fresh);
  std::printf("sharp lobe, halfdiff-hsh 6: rel_rms %.4f %% unwarped, %.4f %% warp 0.5\n", 100 * e_plain, 100 * e_warp);
  EXPECT_LT(e_warp, 0.05);
  EXPECT_GT(e_plain, 4 * e_warp);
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

// Data in the span of a fitted halfdiff-hsh model (its own predictions) is
// fitted by halfdiff-hsh-aniso of the same order with the same predictions:
// the isotropic family is a subspace of the anisotropic one.
TEST(HalfDiffFit, AnisotropicFamilyReproducesIsotropicModels) {
  const auto ct = MakeAnalyticBrdf("cook-torrance");
  Measurements m = UniformSamples(*ct, 4000, 3);
  FitOptions o = CosCosQr(hsh::Family::kHalfDiffHsh, 4);
  o.physical_checks = false;
  o.nonreciprocal_check = false;
  const FitReport iso = Fit(m, o);
  m.value = PredictBrdf(iso.model, m.x);  // exactly in the span (target f cos cos)
  o.family = hsh::Family::kHalfDiffHshAniso;
  const FitReport aniso = Fit(m, o);
  ASSERT_EQ(aniso.model.n_coefficients(), 325);
  const hsh::DirectionPairs fresh = UniformPairs(2000, 4);
  const Eigen::MatrixXd want = PredictBrdf(iso.model, fresh), got = PredictBrdf(aniso.model, fresh);
  const double err = ((got - want).array() / want.array()).abs().maxCoeff();
  // Exact data: ~eps times the design condition (2.8e3 for halfdiff-hsh-aniso
  // order 4 at uniform pairs, docs/HALFDIFF.md), divided by
  // cos t_i cos t_o >= ~1e-4 here; measured 2.7e-11.
  EXPECT_LT(err, 1e-8);
  std::printf("halfdiff-hsh-aniso refit of a halfdiff-hsh model: max rel diff %.2g\n", err);
}

// The anisotropic signal f(u_i, u_o) - f(R u_i, R u_o), R a rotation by 90
// degrees about the normal, at the pairs of `fresh` within 80 degrees (both
// pairs): nrmse of a model's prediction of it. An isotropic model predicts 0
// (nrmse 1).
double AnisotropyNrmse80(const Model& model, const AnalyticBrdf& brdf, const hsh::DirectionPairs& fresh) {
  std::vector<Eigen::Index> keep;
  const double limit = 80 * hsh::kPi / 180;
  for (Eigen::Index s = 0; s < fresh.size(); ++s)
    if (fresh.theta_i[s] <= limit && fresh.theta_o[s] <= limit) keep.push_back(s);
  hsh::DirectionPairs x(static_cast<Eigen::Index>(keep.size())), r(x.size());
  for (size_t k = 0; k < keep.size(); ++k) {
    const hsh::Direction in = fresh.in(keep[k]), out = fresh.out(keep[k]);
    x.set(static_cast<Eigen::Index>(k), in, out);
    r.set(static_cast<Eigen::Index>(k), {in.theta, std::fmod(in.phi + hsh::kPi / 2, 2 * hsh::kPi)},
          {out.theta, std::fmod(out.phi + hsh::kPi / 2, 2 * hsh::kPi)});
  }
  const Eigen::VectorXd truth = brdf.Evaluate(x) - brdf.Evaluate(r);
  const Eigen::VectorXd pred = PredictBrdf(model, x).col(0) - PredictBrdf(model, r).col(0);
  return (pred - truth).norm() / truth.norm();
}

// Anisotropic Cook-Torrance (m_x 0.2, m_y 0.4, phi_a 0: the defaults of
// `hshfit synth --model cook-torrance-aniso`), the reference set-up of
// docs/HALFDIFF.md (30 000 uniform pairs, seed 1; plain least squares on
// f cos t_i cos t_o; rel_rms of f at fresh pairs, seed 2, within 80 degrees)
// = tools/halfdiff_study.sh. Measured rel_rms: halfdiff-hsh-aniso order 4
// (325 coefficients) 5.04 %, helmholtz-hsh order 4 (325) 14.0 %, halfdiff-hsh
// order 4 (45) 5.64 % and order 9 (300) 3.93 %. So at comparable size the
// anisotropic family beats helmholtz-hsh (2.8x) but NOT the isotropic
// halfdiff-hsh: this lobe needs theta_h resolution, which halfdiff-hsh-aniso
// buys at (N+1)^2 functions per order; halfdiff-hsh levels off at ~3.9 %
// (orders 8-12, the part of f it cannot represent), which the anisotropic
// family reaches at order 5 (648, 3.91 %). What only the anisotropic family
// captures is the phi_h dependence: the anisotropic signal (see
// AnisotropyNrmse80) is predicted with nrmse 0.734 (helmholtz-hsh 0.834;
// halfdiff-hsh 1: nothing). Guards: the measured ratios with margin (the
// computation is deterministic; the margins cover rounding differences
// across compilers and BLAS, not regressions).
TEST(HalfDiffFit, AnisotropicCookTorranceNeedsTheAnisotropicFamily) {
  const auto ct = MakeAnalyticBrdf("cook-torrance-aniso");
  const Measurements m = UniformSamples(*ct, 30000, 1);
  const hsh::DirectionPairs fresh = UniformPairs(29400, 2);

  FitOptions o = CosCosQr(hsh::Family::kHalfDiffHshAniso, 4);
  o.physical_checks = true;      // CheckPhysics accepts the family
  o.nonreciprocal_check = true;  // and fits its odd-q complement
  const FitReport a = Fit(m, o);
  ASSERT_EQ(a.model.n_coefficients(), 325);
  EXPECT_TRUE(a.physics_checked);
  EXPECT_GE(a.nonreciprocal_energy_fraction, 0.0);
  const Model h = Fit(m, CosCosQr(hsh::Family::kHelmholtzHsh, 4)).model;
  const Model i4 = Fit(m, CosCosQr(hsh::Family::kHalfDiffHsh, 4)).model;
  const double e_a = RelRms80(a.model, *ct, fresh), e_h = RelRms80(h, *ct, fresh), e_i4 = RelRms80(i4, *ct, fresh);
  const double s_a = AnisotropyNrmse80(a.model, *ct, fresh), s_h = AnisotropyNrmse80(h, *ct, fresh),
               s_i4 = AnisotropyNrmse80(i4, *ct, fresh);
  std::printf("rel_rms (theta <= 80 deg): halfdiff-hsh-aniso 4 %.4f %%, helmholtz-hsh 4 %.4f %%, halfdiff-hsh 4 %.4f %%\n",
              100 * e_a, 100 * e_h, 100 * e_i4);
  std::printf("anisotropic signal nrmse: halfdiff-hsh-aniso 4 %.4f, helmholtz-hsh 4 %.4f, halfdiff-hsh 4 %.4f\n", s_a,
              s_h, s_i4);
  // Coefficient energy by kind: m != 0 (phi_h dependence) and q < 0
  // (sin(q phi_d)), which vanish for this model in the limit of exact
  // projection (a V-cavity microfacet model is even in phi_d, basis.h).
  double e_all = 0, e_m = 0, e_sin = 0;
  for (int j = 0; j < a.model.n_coefficients(); ++j) {
    const double c2 = a.model.coefficients(j, 0) * a.model.coefficients(j, 0);
    e_all += c2;
    if (a.model.index[j].m != 0) e_m += c2;
    if (a.model.index[j].q < 0) e_sin += c2;
  }
  std::printf("halfdiff-hsh-aniso 4 coefficient energy: m != 0 %.3g, q < 0 %.3g\n", e_m / e_all, e_sin / e_all);
  EXPECT_GT(e_m / e_all, 0.005);  // measured 0.0148
  // Not exactly 0: random pairs are not mirror-symmetric, so the truncation
  // error leaks into the sin terms; measured 1.3e-4.
  EXPECT_LT(e_sin / e_all, 1e-3);
  EXPECT_LT(e_a, e_h / 2);      // measured 2.8x
  EXPECT_LT(e_a, 0.95 * e_i4);  // measured 0.89x at equal order
  EXPECT_LT(s_a, 0.8);          // measured 0.734
  EXPECT_LT(s_a, 0.95 * s_h);   // measured 0.88x
  // An isotropic model's prediction does not change under the rotation (up
  // to the rounding of the rotated azimuths, ~1e-13 relative).
  EXPECT_NEAR(s_i4, 1.0, 1e-9);
}

}  // namespace
}  // namespace hshfit
