// Tests of fitter/src/synth/analytic_brdf.cpp: hand-computed values, reciprocity,
// non-negativity, horizon handling, energy conservation (furnace tests by
// quadrature), Oren-Nayar's Lambert limit, the factory and skin statistics.
#include "hshfit/analytic_brdf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "hsh/error.h"
#include "hsh/quadrature.h"
#include "hshfit/sampling.h"

namespace hshfit {
namespace {

using hsh::Direction;
using hsh::kPi;
constexpr double kDeg = kPi / 180;

// Relative agreement with values computed independently in Python (double
// precision, math module; script below). The two evaluate the same formulas
// along different routes (acos/atan2/tan in Python, slopes s_x / s_z here),
// so they differ by rounding amplified by the exponent of D (|q| <~ 10):
// ~1e-14. 1e-12 leaves a margin and still catches any formula slip.
constexpr double kHandTol = 1e-12;

// from math import *
// def vec(t,p): return (sin(t)*cos(p), sin(t)*sin(p), cos(t))
// def dot(a,b): return sum(x*y for x,y in zip(a,b))
// def fres(c,n):
//     g=sqrt(n*n-1+c*c)
//     return 0.5*((g-c)/(g+c))**2*(1+((c*(g+c)-1)/(c*(g-c)+1))**2)
// def ct(ti,pi_,to,po,rho_d,rho_s,mx,my,pa,n):
//     ui,uo=vec(ti,pi_),vec(to,po)
//     s=[a+b for a,b in zip(ui,uo)]; L=sqrt(dot(s,s)); h=[x/L for x in s]
//     ch=h[2]; cd=dot(ui,h); th=acos(ch); ph=atan2(h[1],h[0])
//     D=exp(-tan(th)**2*(cos(ph-pa)**2/mx**2+sin(ph-pa)**2/my**2))/(pi*mx*my*ch**4)
//     G=min(1,2*ch*cos(to)/dot(uo,h),2*ch*cos(ti)/dot(uo,h))
//     return rho_d/pi+rho_s*fres(cd,n)*D*G/(4*cos(ti)*cos(to))
// def on(ti,pi_,to,po,rho,s):
//     A=1-0.5*s*s/(s*s+0.33); B=0.45*s*s/(s*s+0.09)
//     return rho/pi*(A+B*max(0,cos(po-pi_))*sin(max(ti,to))*tan(min(ti,to)))
// d=pi/180
// ct(30*d,0,35*d,pi,1-0.3753,0.3753,0.3032,0.3032,0,1.4433)  # 0.21456815585378425
// ct(20*d,10*d,60*d,100*d,1-0.3753,0.3753,0.3032,0.3032,0,1.4433)  # 0.19934522864555132
// ct(30*d,0,40*d,160*d,0.5,0.4,0.2,0.4,0.3,1.5)  # 0.18232192940324327
// on(40*d,0,60*d,30*d,1,0.5)  # 0.3159910635528626
// on(70*d,200*d,20*d,170*d,0.8,0.3)  # 0.24433510732185032
// fres(0.5,1.4433)  # 0.07958502156060526
TEST(AnalyticBrdf, MatchesHandComputedValues) {
  struct Case {
    const char* model;
    BrdfParameters p;
    Direction in, out;
    double expected;
  };
  const Case cases[] = {
      {"cook-torrance", {}, {30 * kDeg, 0}, {35 * kDeg, kPi}, 0.21456815585378425},
      {"cook-torrance", {}, {20 * kDeg, 10 * kDeg}, {60 * kDeg, 100 * kDeg}, 0.19934522864555132},
      {"cook-torrance-aniso",
       {{"rho_d", 0.5}, {"rho_s", 0.4}, {"m_x", 0.2}, {"m_y", 0.4}, {"phi_a", 0.3}, {"n_ior", 1.5}},
       {30 * kDeg, 0},
       {40 * kDeg, 160 * kDeg},
       0.18232192940324327},
      {"oren-nayar", {}, {40 * kDeg, 0}, {60 * kDeg, 30 * kDeg}, 0.3159910635528626},
      {"oren-nayar",
       {{"rho", 0.8}, {"sigma", 0.3}},
       {70 * kDeg, 200 * kDeg},
       {20 * kDeg, 170 * kDeg},
       0.24433510732185032},
  };
  for (const auto& c : cases) {
    const auto f = MakeAnalyticBrdf(c.model, c.p);
    const double v = f->Evaluate(c.in, c.out);
    EXPECT_NEAR(v, c.expected, kHandTol * c.expected)
        << f->Describe() << " at t_i " << c.in.theta << " p_i " << c.in.phi << " t_o "
        << c.out.theta << " p_o " << c.out.phi;
  }
  EXPECT_NEAR(FresnelDielectric(0.5, 1.4433), 0.07958502156060526, kHandTol * 0.0796);
}

TEST(AnalyticBrdf, FresnelLimits) {
  // Normal incidence: ((n - 1) / (n + 1))^2 = 0.04 for n = 1.5; a few ulps.
  EXPECT_NEAR(FresnelDielectric(1.0, 1.5), 0.04, 1e-15);
  // Grazing incidence reflects everything (g = sqrt(n^2 - 1), t = -1): exact.
  EXPECT_EQ(FresnelDielectric(0.0, 1.4433), 1.0);
  // Matched index reflects nothing (g = c): exact.
  EXPECT_EQ(FresnelDielectric(0.7, 1.0), 0.0);
  // Total internal reflection for n < 1 beyond the critical angle.
  EXPECT_EQ(FresnelDielectric(0.1, 0.8), 1.0);
}

// Random pairs uniform on Omega x Omega plus pairs at and near the horizon
// (theta = pi/2 exactly, within the input tolerance beyond it, opposite
// azimuths) and at the normal.
hsh::DirectionPairs TestPairs() {
  SamplingOptions o;
  o.count = 5000;
  o.seed = 42;
  hsh::DirectionPairs x = Sample(Sampling::kUniform, o);
  const Direction special[] = {{0, 0},           {kPi / 2, 0},           {kPi / 2, kPi},
                               {kPi / 2 + 1e-9, 1}, {kPi / 2 - 1e-7, 2},  {1e-12, 3},
                               {30 * kDeg, kPi}, {89.99 * kDeg, 0.5}};
  const Eigen::Index n0 = x.size();
  const Eigen::Index n = sizeof special / sizeof special[0];
  hsh::DirectionPairs all(n0 + n * n);
  for (Eigen::Index s = 0; s < n0; ++s) all.set(s, x.in(s), x.out(s));
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b < n; ++b) all.set(n0 + a * n + b, special[a], special[b]);
  return all;
}

std::vector<std::unique_ptr<AnalyticBrdf>> AllModels() {
  std::vector<std::unique_ptr<AnalyticBrdf>> all;
  for (BrdfModel m : AllBrdfModels()) all.push_back(MakeAnalyticBrdf(m));
  all.push_back(MakeAnalyticBrdf("cook-torrance", {{"m", 0.05}, {"rho_s", 1.0}}));
  all.push_back(MakeAnalyticBrdf("cook-torrance-aniso", {{"m_x", 0.05}, {"m_y", 0.6}, {"phi_a", 1.1}}));
  all.push_back(MakeAnalyticBrdf("oren-nayar", {{"sigma", 1.0}}));
  return all;
}

TEST(AnalyticBrdf, ReciprocalNonNegativeAndFinite) {
  const hsh::DirectionPairs x = TestPairs();
  for (const auto& f : AllModels()) {
    double worst = 0;
    for (Eigen::Index s = 0; s < x.size(); ++s) {
      const double ab = f->Evaluate(x.in(s), x.out(s)), ba = f->Evaluate(x.out(s), x.in(s));
      ASSERT_TRUE(std::isfinite(ab) && ab >= 0)
          << f->Describe() << " = " << ab << " at row " << s << ": t_i " << x.theta_i[s]
          << " p_i " << x.phi_i[s] << " t_o " << x.theta_o[s] << " p_o " << x.phi_o[s];
      worst = std::max(worst, std::abs(ab - ba) / std::max(ab, 1e-300));
    }
    // Reciprocity to 1e-14 relative; in fact exact, since Evaluate orders
    // the pair canonically before the formula runs.
    EXPECT_LE(worst, 1e-14) << f->Describe();
    EXPECT_EQ(worst, 0.0) << f->Describe() << ": reciprocity is no longer bit-exact";
  }
}

TEST(AnalyticBrdf, HorizonIsClampedAndContinuous) {
  const auto ct = MakeAnalyticBrdf(BrdfModel::kCookTorrance);
  const Direction in{40 * kDeg, 0};
  // Beyond the horizon within the input tolerance = at the horizon (theta clamped).
  EXPECT_EQ(ct->Evaluate(in, {kPi / 2 + 1e-9, 3.0}), ct->Evaluate(in, {kPi / 2, 3.0}));
  // One direction at the horizon: G / cos t_o stays bounded, so f is close
  // to its limit: the relative change over the last 1e-7 rad is O(1e-7)
  // (the derivative is O(1)); 1e-5 bounds it with margin.
  for (double phi : {0.0, 1.0, kPi}) {
    const double at = ct->Evaluate(in, {kPi / 2, phi}), near = ct->Evaluate(in, {kPi / 2 - 1e-7, phi});
    EXPECT_NEAR(at, near, 1e-5 * near) << "phi_o " << phi;
  }
  // Both at the horizon, opposite: h is the normal, the model diverges; the
  // value is finite (clamped cosines) and large.
  const double opposite = ct->Evaluate({kPi / 2, 0}, {kPi / 2, kPi});
  EXPECT_TRUE(std::isfinite(opposite));
  EXPECT_GT(opposite, 1e6);
}

TEST(AnalyticBrdf, OrenNayarSigmaZeroIsLambert) {
  const hsh::DirectionPairs x = TestPairs();
  for (double rho : {1.0, 0.37, 0.0}) {
    const auto f = MakeAnalyticBrdf("oren-nayar", {{"rho", rho}, {"sigma", 0.0}});
    // A = 1 and B = 0 exactly, so f = rho / pi * (1 + 0): exactly equal.
    for (Eigen::Index s = 0; s < x.size(); ++s) ASSERT_EQ(f->Evaluate(x.in(s), x.out(s)), rho / kPi);
  }
}

TEST(AnalyticBrdf, AnisotropicModel) {
  const hsh::DirectionPairs x = TestPairs();
  // m_x = m_y reduces exactly to the isotropic model, whatever phi_a.
  const auto iso = MakeAnalyticBrdf("cook-torrance", {{"m", 0.25}});
  const auto same = MakeAnalyticBrdf("cook-torrance-aniso", {{"m_x", 0.25}, {"m_y", 0.25}, {"phi_a", 0.7}});
  EXPECT_TRUE(same->isotropic());
  for (Eigen::Index s = 0; s < x.size(); ++s)
    ASSERT_EQ(same->Evaluate(x.in(s), x.out(s)), iso->Evaluate(x.in(s), x.out(s))) << "row " << s;
  // Rotating both azimuths and phi_a together leaves f unchanged (up to
  // rounding of the rotated slopes, amplified by exp: 1e-12); rotating only
  // the directions changes it by far more.
  const BrdfParameters p = {{"m_x", 0.15}, {"m_y", 0.45}, {"phi_a", 0.3}, {"rho_d", 0.0}};
  BrdfParameters rotated_p = p;
  const double delta = 0.9;
  rotated_p["phi_a"] += delta;
  const auto f = MakeAnalyticBrdf("cook-torrance-aniso", p);
  const auto rotated = MakeAnalyticBrdf("cook-torrance-aniso", rotated_p);
  EXPECT_FALSE(f->isotropic());
  const Direction in{35 * kDeg, 0.2}, out{40 * kDeg, 0.2 + 2.8};
  const Direction in_r{in.theta, in.phi + delta}, out_r{out.theta, out.phi + delta};
  EXPECT_NEAR(rotated->Evaluate(in_r, out_r), f->Evaluate(in, out), 1e-12 * f->Evaluate(in, out));
  EXPECT_GT(std::abs(f->Evaluate(in_r, out_r) - f->Evaluate(in, out)), 0.1 * f->Evaluate(in, out));
}

// Directional albedo of the specular lobe alone (rho_d = 0, rho_s = 1) by
// quadrature over the half vector: a(u_i) = integral f cos t_o d omega_o =
// integral f cos t_o 4 cos t_d d omega_h over the h whose mirror direction
// u_o = 2 (u_i . h) h - u_i is above the horizon. In this variable the peak
// of D is a smooth bump of width m around the normal, which the
// Gauss-Legendre rule in cos t_h resolves (its nodes crowd towards
// cos t_h = 1), whereas in d omega_o the peak moves to the horizon at
// grazing incidence and a 1000 x 1000 rule still misses it by 50 % at 89.9
// degrees (m = 0.05). Measured: 300 x 300 and 1000 x 1000 rules agree to
// 5e-4 at the worst node (m = 0.05, 89.9 degrees), < 1e-6 for t_i <= 60.
double SpecularAlbedo(const AnalyticBrdf& f, const Direction& in, const hsh::HemisphereQuadrature& q) {
  const Eigen::Vector3d u_i = hsh::ToCartesian(in);
  double a = 0;
  for (size_t k = 0; k < q.directions.size(); ++k) {
    const Eigen::Vector3d h = hsh::ToCartesian(q.directions[k]);
    const double cos_d = u_i.dot(h);
    const Eigen::Vector3d u_o = 2 * cos_d * h - u_i;
    if (cos_d <= 0 || u_o.z() <= 0) continue;
    a += q.weights[k] * f.Evaluate(in, hsh::FromCartesian(u_o)) * u_o.z() * 4 * cos_d;
  }
  return a;
}

const double kIncidences[] = {0, 15, 30, 45, 60, 70, 75, 80, 85, 88, 89, 89.9};

TEST(AnalyticBrdf, CookTorranceAlbedoAtMostOne) {
  const auto q = hsh::MakeHemisphereQuadrature(300, 300);
  // The paper's range of m: N(0.3032, 0.0891) within about +-3 sigma.
  double worst = 0, worst_m = 0, worst_t = 0;
  for (double m : {0.05, 0.1, 0.2, 0.3032, 0.4, 0.5, 0.6}) {
    const auto spec = MakeAnalyticBrdf("cook-torrance", {{"m", m}, {"rho_s", 1.0}, {"rho_d", 0.0}});
    for (double t : kIncidences) {
      const double a_s = SpecularAlbedo(*spec, {t * kDeg, 0}, q);
      if (a_s > worst) worst = a_s, worst_m = m, worst_t = t;
      // Total albedo rho_d + rho_s a_s for rho_d = 1 - rho_s over the
      // paper's rho_s range [0, 1] (linear in rho_s, so the ends and the
      // mean suffice): <= 1 exactly when a_s <= 1.
      for (double rho_s : {0.0, 0.3753, 1.0}) EXPECT_LE((1 - rho_s) + rho_s * a_s, 1.0) << "m " << m << " t_i " << t;
      // The bound of the header's argument, with the quadrature error
      // (<= 5e-4, above) far inside the margin that was measured.
      EXPECT_LT(a_s, 0.9) << "m " << m << " t_i " << t;
    }
  }
  std::printf("max Cook-Torrance specular albedo %.6f at m %.4f, theta_i %.1f deg\n", worst,
              worst_m, worst_t);
  // The diffuse term alone integrates to rho_d: Gauss-Legendre in cos t_o is
  // exact for the integrand rho_d cos t_o / pi (rounding only: 1e-13).
  const auto diffuse = MakeAnalyticBrdf("cook-torrance", {{"rho_s", 0.0}, {"rho_d", 0.8}});
  const auto out = hsh::MakeHemisphereQuadrature(8, 8);
  double a_d = 0;
  for (size_t k = 0; k < out.directions.size(); ++k)
    a_d += out.weights[k] * diffuse->Evaluate({1.0, 0}, out.directions[k]) * std::cos(out.directions[k].theta);
  EXPECT_NEAR(a_d, 0.8, 1e-13);
}

TEST(AnalyticBrdf, AnisotropicAlbedoAtMostOne) {
  const auto q = hsh::MakeHemisphereQuadrature(300, 300);
  const double widths[][2] = {{0.05, 0.6}, {0.6, 0.05}, {0.1, 0.3}, {0.3032, 0.5}};
  double worst = 0;
  for (const auto& w : widths) {
    const auto spec = MakeAnalyticBrdf(
        "cook-torrance-aniso",
        {{"m_x", w[0]}, {"m_y", w[1]}, {"phi_a", 0.3}, {"rho_s", 1.0}, {"rho_d", 0.0}});
    for (double phi_i : {0.0, kPi / 4, kPi / 2})
      for (double t : kIncidences) {
        const double a_s = SpecularAlbedo(*spec, {t * kDeg, phi_i}, q);
        worst = std::max(worst, a_s);
        // As for the isotropic model: a_s <= 1 with a margin far above the
        // quadrature error (the narrow width 0.05 is resolved as above).
        EXPECT_LT(a_s, 0.9) << spec->Describe() << " t_i " << t << " phi_i " << phi_i;
      }
  }
  std::printf("max anisotropic specular albedo %.6f\n", worst);
}

// Closed form of the Oren-Nayar qualitative albedo: A + B K(t_i) with
// K(t) = (2 / pi) [sin t (t / 2 - sin 2t / 4) + tan t (1 - sin^3 t) / 3]
// (integrate max(0, cos dphi) over dphi -> 2, then sin alpha tan beta cos t_o
// sin t_o over t_o split at t_i); K rises from 0 to 1/2 at grazing.
double OrenNayarAlbedo(double sigma, double t) {
  const double s2 = sigma * sigma;
  const double a = 1 - 0.5 * s2 / (s2 + 0.33), b = 0.45 * s2 / (s2 + 0.09);
  const double k = 2 / kPi *
                   (std::sin(t) * (t / 2 - std::sin(2 * t) / 4) +
                    std::tan(t) * (1 - std::pow(std::sin(t), 3)) / 3);
  return a + b * k;
}

double Albedo(const AnalyticBrdf& f, const Direction& in, const hsh::HemisphereQuadrature& q) {
  double a = 0;
  for (size_t k = 0; k < q.directions.size(); ++k)
    a += q.weights[k] * f.Evaluate(in, q.directions[k]) * std::cos(q.directions[k].theta);
  return a;
}

TEST(AnalyticBrdf, OrenNayarAlbedo) {
  const auto q = hsh::MakeHemisphereQuadrature(400, 400);
  double worst = 0, worst_sigma = 0;
  for (double sigma : {0.0, 0.1, 0.2, 0.3, 0.33, 0.5, 0.75, 1.0}) {
    const auto f = MakeAnalyticBrdf("oren-nayar", {{"sigma", sigma}});
    for (double t : kIncidences) {
      const double a = Albedo(*f, {t * kDeg, 0}, q);
      // The integrand has kinks (t_o = t_i, cos dphi = 0) that cap the rule's
      // accuracy at O(n^-2): measured < 6e-6 against the closed form.
      EXPECT_NEAR(a, OrenNayarAlbedo(sigma, t * kDeg), 5e-5) << "sigma " << sigma << " t_i " << t;
      // Energy conserving (rho = 1) up to 60 degrees for every sigma of the
      // paper's range [0, 1]...
      if (t <= 60) {
        EXPECT_LE(a, 1.0 + 1e-12) << "sigma " << sigma << " t_i " << t;
      }
      if (a > worst) worst = a, worst_sigma = sigma;
    }
  }
  // ...but not beyond: the qualitative model's albedo tends to A + B / 2 at
  // grazing, above 1 for 0 < sigma < 0.326. This is a property of the model
  // of CONVENTIONS 4, not of the code; the maximum of A + B / 2 over sigma is
  // 1.015179 at sigma = 0.1985 (sigma^2 = 0.0394). Pinned (to 1e-6, the
  // flatness of the maximum over sigma) so that a change of the model is noticed.
  std::printf("max Oren-Nayar albedo %.6f at sigma %.3f (grazing)\n", worst, worst_sigma);
  EXPECT_GT(worst, 1.01);
  EXPECT_NEAR(OrenNayarAlbedo(0.1985, kPi / 2 - 1e-9), 1.015179, 1e-6);
}

TEST(AnalyticBrdf, FactoryDefaultsAndValidation) {
  for (BrdfModel m : AllBrdfModels()) EXPECT_EQ(BrdfModelFromString(ToString(m)), m);
  EXPECT_THROW(BrdfModelFromString("ward"), hsh::Error);
  const auto ct = MakeAnalyticBrdf("cook-torrance");
  EXPECT_EQ(ct->name(), "cook-torrance");
  EXPECT_TRUE(ct->isotropic());
  const BrdfParameters d = ct->parameters();
  EXPECT_EQ(d.at("m"), 0.3032);
  EXPECT_EQ(d.at("rho_s"), 0.3753);
  EXPECT_EQ(d.at("rho_d"), 1 - 0.3753);
  EXPECT_EQ(d.at("n_ior"), 1.4433);
  // rho_d follows a given rho_s unless given itself.
  EXPECT_EQ(MakeAnalyticBrdf("cook-torrance", {{"rho_s", 0.2}})->parameters().at("rho_d"), 0.8);
  EXPECT_EQ(MakeAnalyticBrdf("cook-torrance", {{"rho_s", 0.2}, {"rho_d", 0.1}})->parameters().at("rho_d"), 0.1);
  const auto on = MakeAnalyticBrdf("oren-nayar");
  EXPECT_EQ(on->parameters().at("rho"), 1.0);
  EXPECT_EQ(on->parameters().at("sigma"), 0.5);
  EXPECT_EQ(ct->Describe(), "cook-torrance(m=0.3032, n_ior=1.4433, rho_d=0.6247, rho_s=0.3753)");
  const std::pair<const char*, BrdfParameters> bad[] = {
      {"cook-torrance", {{"m", 0.0}}},        {"cook-torrance", {{"m", -0.1}}},
      {"cook-torrance", {{"rho_s", -0.01}}},  {"cook-torrance", {{"rho_s", 0.7}, {"rho_d", 0.5}}},
      {"cook-torrance", {{"n_ior", 0.0}}},    {"cook-torrance", {{"m", NAN}}},
      {"cook-torrance", {{"sigma", 0.3}}},    {"oren-nayar", {{"rho", 1.5}}},
      {"oren-nayar", {{"sigma", -0.1}}},      {"cook-torrance-aniso", {{"m_y", 0.0}}},
  };
  for (const auto& [model, p] : bad) EXPECT_THROW(MakeAnalyticBrdf(model, p), hsh::Error) << model;
  try {
    MakeAnalyticBrdf("cook-torrance", {{"m", -1.0}});
    FAIL();
  } catch (const hsh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("m must be > 0"), std::string::npos) << e.what();
  }
}

TEST(AnalyticBrdf, SkinStatistics) {
  const int n = 20000;
  const auto a = SampleSkinParameters(n, 7), b = SampleSkinParameters(n, 7);
  EXPECT_EQ(a, b);  // same seed, same draws
  EXPECT_NE(a, SampleSkinParameters(n, 8));
  double sum_m = 0, sum_r = 0;
  for (const auto& p : a) {
    ASSERT_GE(p.at("m"), SkinStatistics::kMinM);
    ASSERT_LE(p.at("m"), SkinStatistics::kMaxM);
    ASSERT_GE(p.at("rho_s"), 0.0);
    ASSERT_LE(p.at("rho_s"), 1.0);
    ASSERT_EQ(p.at("rho_d"), 1 - p.at("rho_s"));
    ASSERT_EQ(p.at("n_ior"), SkinStatistics::kNIor);
    EXPECT_NO_THROW(MakeAnalyticBrdf("cook-torrance", p));
    sum_m += p.at("m"), sum_r += p.at("rho_s");
  }
  // Sample means within 5 standard errors (std / sqrt(n): 6.3e-4 for m,
  // 1.2e-3 for rho_s); clipping shifts the rho_s mean by only +6.6e-4.
  EXPECT_NEAR(sum_m / n, SkinStatistics::kMeanM, 5 * SkinStatistics::kStdM / std::sqrt(n));
  EXPECT_NEAR(sum_r / n, SkinStatistics::kMeanRhoS, 5 * SkinStatistics::kStdRhoS / std::sqrt(n));
}

}  // namespace
}  // namespace hshfit
