// Rusinkiewicz half/difference coordinates (halfdiff.h): round trips, known
// configurations (mirror, u_i == u_o, in-plane pairs), the swap rule, the
// pole and the horizon, and the batch forms.
#include "hsh/halfdiff.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "test_util.h"

namespace hsh {
namespace {

using test::Str;

// Round trips: a few rotations and atan2 calls, each within an ulp or two;
// the bound, measured <= 1.1e-15 (vectors) here.
constexpr double kRoundTripTol = 1e-12;
// Angles of configurations known in closed form, computed through the same
// few rotations: a few ulps of pi.
constexpr double kKnownTol = 1e-14;

std::string StrHd(const HalfDiff& hd) {
  return "(theta_h=" + std::to_string(hd.theta_h) + ", phi_h=" + std::to_string(hd.phi_h) +
         ", theta_d=" + std::to_string(hd.theta_d) + ", phi_d=" + std::to_string(hd.phi_d) + ")";
}

// Difference of two azimuths modulo 2 pi, in [0, pi].
double AzimuthDiff(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 2 * kPi);
  return std::min(d, 2 * kPi - d);
}

TEST(HalfDiff, RoundTripFromDirections) {
  const DirectionPairs x = test::RandomPairs(2000, 11);
  double worst = 0;
  for (Eigen::Index s = 0; s < x.size(); ++s) {
    const HalfDiff hd = ToHalfDiff(x.in(s), x.out(s));
    Eigen::Vector3d ui, uo;
    FromHalfDiff(hd, &ui, &uo);
    const double e = std::max((ui - ToCartesian(x.in(s))).norm(), (uo - ToCartesian(x.out(s))).norm());
    worst = std::max(worst, e);
    ASSERT_LE(e, kRoundTripTol) << test::StrPair(x, s) << " -> " << StrHd(hd);
    Direction in, out;
    ASSERT_TRUE(FromHalfDiff(hd, &in, &out)) << test::StrPair(x, s) << " -> " << StrHd(hd);
    ASSERT_NEAR(in.theta, x.theta_i[s], kRoundTripTol) << test::StrPair(x, s);
    ASSERT_NEAR(out.theta, x.theta_o[s], kRoundTripTol) << test::StrPair(x, s);
  }
  test::RecordValue("max_vector_err", worst);
}

// Random (h, d) angles -> pairs -> angles, over the whole box (below the
// horizon too, through the vector form), away from the pole of h and of d
// where the azimuths are undefined.
TEST(HalfDiff, RoundTripFromAngles) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    HalfDiff hd;
    hd.theta_h = 1e-3 + (kPi / 2 - 1e-3) * u(rng);
    hd.phi_h = 2 * kPi * u(rng);
    hd.theta_d = 1e-3 + (kPi / 2 - 1e-3) * u(rng);
    hd.phi_d = 2 * kPi * u(rng);
    Eigen::Vector3d ui, uo;
    FromHalfDiff(hd, &ui, &uo);
    const HalfDiff back = ToHalfDiff(ui, uo);
    const std::string where = StrHd(hd) + " -> " + StrHd(back);
    // Azimuth errors scale as 1 / sin(polar angle), >= 1e-3 here.
    ASSERT_NEAR(back.theta_h, hd.theta_h, kRoundTripTol) << where;
    ASSERT_NEAR(back.theta_d, hd.theta_d, kRoundTripTol) << where;
    ASSERT_LE(AzimuthDiff(back.phi_h, hd.phi_h), kRoundTripTol * 1e3) << where;
    ASSERT_LE(AzimuthDiff(back.phi_d, hd.phi_d), kRoundTripTol * 1e3) << where;
    ASSERT_TRUE(back.phi_h >= 0 && back.phi_h < 2 * kPi && back.phi_d >= 0 && back.phi_d < 2 * kPi) << where;
  }
}

TEST(HalfDiff, MirrorDirectionHasHalfVectorAtThePole) {
  // (At theta = pi/2 the mirror direction is -u_i: no half vector, see Horizon.)
  for (double theta : {0.0, 0.2, 0.9, 1.4, 1.55}) {
    for (double phi : {0.0, 0.5, 3.0, 5.5}) {
      const Direction in{theta, phi}, out{theta, std::fmod(phi + kPi, 2 * kPi)};
      const HalfDiff hd = ToHalfDiff(in, out);
      EXPECT_LE(hd.theta_h, kKnownTol) << Str(in) << " " << StrHd(hd);
      EXPECT_NEAR(hd.theta_d, theta, kKnownTol) << Str(in) << " " << StrHd(hd);
    }
  }
  // Exactly at the pole (vectors with exact zeros): the identity frame.
  const double t = 0.7;
  const HalfDiff hd = ToHalfDiff(Eigen::Vector3d(std::sin(t), 0, std::cos(t)),
                                 Eigen::Vector3d(-std::sin(t), 0, std::cos(t)));
  EXPECT_EQ(hd.theta_h, 0.0) << StrHd(hd);
  EXPECT_EQ(hd.phi_h, 0.0) << StrHd(hd);
  EXPECT_EQ(hd.theta_d, t) << StrHd(hd);
  EXPECT_EQ(hd.phi_d, 0.0) << StrHd(hd);
  // Both at the normal: everything zero.
  const HalfDiff n = ToHalfDiff(Direction{0, 0}, Direction{0, 2.0});
  EXPECT_EQ(n.theta_h, 0.0);
  EXPECT_EQ(n.phi_h, 0.0);
  EXPECT_EQ(n.theta_d, 0.0);
}

TEST(HalfDiff, EqualDirectionsHaveZeroDifferenceAngle) {
  const auto d = test::RandomDirections(200, 13);
  for (const Direction& u : d) {
    const HalfDiff hd = ToHalfDiff(u, u);
    EXPECT_LE(hd.theta_d, kKnownTol) << Str(u) << " " << StrHd(hd);
    EXPECT_NEAR(hd.theta_h, u.theta, kKnownTol) << Str(u) << " " << StrHd(hd);
    if (u.theta > 1e-6) {
      EXPECT_LE(AzimuthDiff(hd.phi_h, u.phi), kKnownTol) << Str(u) << " " << StrHd(hd);
    }
  }
}

// In the plane y = 0: u_i at +a, u_o at -b (towards phi = pi). For a > b the
// half vector leans towards +x by (a - b) / 2 and d lies at (a + b) / 2 in
// the +x direction; for a < b, h leans towards phi = pi and d towards -x.
TEST(HalfDiff, InPlanePairs) {
  for (double a : {0.1, 0.6, 1.2, 1.5}) {
    for (double b : {0.05, 0.4, 1.0, 1.55}) {
      // Vectors with exact zeros (Direction{b, pi} would have y = sin(b) sin(pi)
      // ~ 1e-16, which moves phi_h by ~1e-16 / sin(theta_h)).
      const HalfDiff hd = ToHalfDiff(Eigen::Vector3d(std::sin(a), 0, std::cos(a)),
                                     Eigen::Vector3d(-std::sin(b), 0, std::cos(b)));
      const std::string where = "a=" + std::to_string(a) + " b=" + std::to_string(b) + " " + StrHd(hd);
      EXPECT_NEAR(hd.theta_h, std::abs(a - b) / 2, kKnownTol) << where;
      EXPECT_NEAR(hd.theta_d, (a + b) / 2, kKnownTol) << where;
      EXPECT_LE(AzimuthDiff(hd.phi_h, a > b ? 0.0 : kPi), kKnownTol) << where;
      EXPECT_LE(AzimuthDiff(hd.phi_d, a > b ? 0.0 : kPi), kKnownTol) << where;
    }
  }
}

// Swapping u_i and u_o keeps h (bit-exactly: u_i + u_o is commutative) and
// theta_d, and adds pi to phi_d.
TEST(HalfDiff, SwapAddsPiToPhiD) {
  const DirectionPairs x = test::RandomPairs(1000, 14);
  for (Eigen::Index s = 0; s < x.size(); ++s) {
    const HalfDiff a = ToHalfDiff(x.in(s), x.out(s)), b = ToHalfDiff(x.out(s), x.in(s));
    const std::string where = test::StrPair(x, s) + " " + StrHd(a) + " / " + StrHd(b);
    ASSERT_EQ(a.theta_h, b.theta_h) << where;
    ASSERT_EQ(a.phi_h, b.phi_h) << where;
    ASSERT_NEAR(a.theta_d, b.theta_d, kKnownTol) << where;
    if (a.theta_d > 1e-6) {
      ASSERT_LE(AzimuthDiff(b.phi_d, a.phi_d + kPi), 1e-12) << where;
    }
  }
}

TEST(HalfDiff, Horizon) {
  // Both grazing, not opposite: h on the horizon too when they are symmetric.
  const HalfDiff g = ToHalfDiff(Direction{kPi / 2, 0.0}, Direction{kPi / 2, kPi / 2});
  EXPECT_NEAR(g.theta_h, kPi / 2, kKnownTol) << StrHd(g);
  EXPECT_NEAR(g.theta_d, kPi / 4, kKnownTol) << StrHd(g);
  // Grazing, not opposite: the round trip holds at and near the horizon.
  for (double eps : {0.0, 1e-9, 1e-6, 1e-3}) {
    const Direction in{kPi / 2 - eps, 0.3}, out{kPi / 2 - eps, 2.3};
    const HalfDiff hd = ToHalfDiff(in, out);
    Eigen::Vector3d ui, uo;
    FromHalfDiff(hd, &ui, &uo);
    EXPECT_LE((ui - ToCartesian(in)).norm(), kRoundTripTol) << "eps=" << eps << " " << StrHd(hd);
    EXPECT_LE((uo - ToCartesian(out)).norm(), kRoundTripTol) << "eps=" << eps << " " << StrHd(hd);
    // Half the angle between them (2.0 on the horizon).
    const double half = std::acos(ToCartesian(in).dot(ToCartesian(out))) / 2;
    EXPECT_NEAR(hd.theta_d, half, kKnownTol) << "eps=" << eps << " " << StrHd(hd);
  }
  // Nearly opposite grazing directions: theta_d -> pi/2 accurately (half the
  // angle between them, pi/2 - |u_i + u_o| / 2 to first order), everything
  // finite; the direction of h, and with it the reconstructed pair, is only
  // determined to ~eps / |u_i + u_o| by the rounded inputs (measured
  // error * |u_i + u_o| <= 8e-17 for |u_i + u_o| from 2e-3 down to 2e-12).
  for (double eps : {1e-3, 1e-6, 1e-9, 1e-12}) {
    const Direction in{kPi / 2 - eps, 0.3}, out{kPi / 2 - eps, 0.3 + kPi - eps};
    const HalfDiff hd = ToHalfDiff(in, out);
    EXPECT_TRUE(std::isfinite(hd.theta_h) && std::isfinite(hd.phi_h) && std::isfinite(hd.phi_d)) << StrHd(hd);
    const double sum = (ToCartesian(in) + ToCartesian(out)).norm();
    EXPECT_NEAR(hd.theta_d, kPi / 2 - sum / 2, 1e-15 + sum * sum) << "eps=" << eps << " " << StrHd(hd);
    Eigen::Vector3d ui, uo;
    FromHalfDiff(hd, &ui, &uo);
    EXPECT_LE((ui - ToCartesian(in)).norm(), kRoundTripTol + 1e-15 / sum) << "eps=" << eps << " " << StrHd(hd);
    EXPECT_LE((uo - ToCartesian(out)).norm(), kRoundTripTol + 1e-15 / sum) << "eps=" << eps << " " << StrHd(hd);
  }
  // Exactly opposite (no half vector): h = normal, d = u_i; the swap rule holds.
  const Eigen::Vector3d v(1, 0, 0);
  const HalfDiff o = ToHalfDiff(v, Eigen::Vector3d(-v));
  EXPECT_EQ(o.theta_h, 0.0);
  EXPECT_EQ(o.phi_h, 0.0);
  EXPECT_NEAR(o.theta_d, kPi / 2, kKnownTol);
  EXPECT_EQ(o.phi_d, 0.0);
  EXPECT_NEAR(ToHalfDiff(Eigen::Vector3d(-v), v).phi_d, kPi, kKnownTol);
}

TEST(HalfDiff, BelowTheHorizonIsReported) {
  // d 80 degrees from an h 80 degrees from the normal, on its far side: u_i
  // at 160 degrees.
  const HalfDiff hd{80 * kPi / 180, 0.0, 80 * kPi / 180, 0.0};
  Direction in, out;
  EXPECT_FALSE(FromHalfDiff(hd, &in, &out));
  EXPECT_NEAR(in.theta, 160 * kPi / 180, kKnownTol) << Str(in);
  EXPECT_NEAR(out.theta, 0.0, kKnownTol) << Str(out);
  // On the horizon within the tolerance: accepted and clamped.
  const HalfDiff edge{kPi / 4, 1.0, kPi / 4, 0.0};
  EXPECT_TRUE(FromHalfDiff(edge, &in, &out));
  EXPECT_LE(in.theta, kPi / 2);
  EXPECT_NEAR(in.theta, kPi / 2, kKnownTol);
  EXPECT_NEAR(out.theta, 0.0, kKnownTol);
}

TEST(HalfDiff, BatchEqualsScalar) {
  const DirectionPairs x = test::RandomPairs(300, 15);
  const HalfDiffBatch hd = ToHalfDiff(x);
  ASSERT_EQ(hd.size(), x.size());
  for (Eigen::Index s = 0; s < x.size(); ++s) {
    const HalfDiff one = ToHalfDiff(x.in(s), x.out(s));
    ASSERT_EQ(hd.theta_h[s], one.theta_h);
    ASSERT_EQ(hd.phi_h[s], one.phi_h);
    ASSERT_EQ(hd.theta_d[s], one.theta_d);
    ASSERT_EQ(hd.phi_d[s], one.phi_d);
  }
  std::vector<bool> above;
  const DirectionPairs back = FromHalfDiff(hd, &above);
  ASSERT_EQ(back.size(), x.size());
  for (Eigen::Index s = 0; s < x.size(); ++s) {
    ASSERT_TRUE(above[static_cast<size_t>(s)]) << test::StrPair(x, s);
    ASSERT_LE((ToCartesian(back.in(s)) - ToCartesian(x.in(s))).norm(), kRoundTripTol) << test::StrPair(x, s);
    ASSERT_LE((ToCartesian(back.out(s)) - ToCartesian(x.out(s))).norm(), kRoundTripTol) << test::StrPair(x, s);
  }
}

// The theta_h warp u = (pi/2) (theta_h / (pi/2))^gamma: known values, the
// ends of [0, pi/2] fixed, monotone on [0, pi], gamma = 1 the identity bit
// for bit, and UnwarpThetaH its inverse.
TEST(HalfDiff, ThetaHWarp) {
  EXPECT_NEAR(WarpThetaH(kPi / 8, 0.5), kPi / 4, kKnownTol);  // (pi/2) sqrt(1/4)
  EXPECT_NEAR(WarpThetaH(kPi / 4, 0.25), (kPi / 2) * std::pow(0.5, 0.25), kKnownTol);
  EXPECT_EQ(WarpThetaH(0.0, 0.35), 0.0);
  EXPECT_NEAR(WarpThetaH(kPi / 2, 0.35), kPi / 2, kKnownTol);
  double prev = -1;
  for (int k = 0; k <= 400; ++k) {
    const double t = kPi * k / 400;
    EXPECT_EQ(WarpThetaH(t, 1.0), t);
    EXPECT_EQ(UnwarpThetaH(t, 1.0), t);
    const double u = WarpThetaH(t, 0.5);
    EXPECT_GT(u, prev) << "theta_h " << t;
    if (t <= kPi / 2) {
      EXPECT_GE(u, t) << "theta_h " << t;  // small theta_h stretched
    }
    prev = u;
    // A pow and its inverse: a few ulps of pi.
    EXPECT_NEAR(UnwarpThetaH(u, 0.5), t, kKnownTol) << "theta_h " << t;
    EXPECT_NEAR(UnwarpThetaH(WarpThetaH(t, 0.35), 0.35), t, kKnownTol) << "theta_h " << t;
  }
  EXPECT_TRUE(ValidThetaHWarp(1.0));
  EXPECT_TRUE(ValidThetaHWarp(0.05));
  EXPECT_FALSE(ValidThetaHWarp(0.0));
  EXPECT_FALSE(ValidThetaHWarp(1.0 + 1e-12));
  EXPECT_FALSE(ValidThetaHWarp(std::numeric_limits<double>::infinity()));
}

}  // namespace
}  // namespace hsh
