#include "brakelab/tire/pacejka_tire.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

constexpr double kFz0 = 4000.0;  // Table A3.1 nominal load

PacejkaDef Symmetric() {
  PacejkaDef d;
  d.symmetric = true;
  return d;
}

// Largest braking (fx_n > 0) force over Fz on a fine slip-ratio scan at α = 0.
double ScannedLongitudinalPeak(const PacejkaTire& t, double fz) {
  double best = 0.0;
  for (int i = 0; i <= 20000; ++i) best = std::max(best, t.Force({i / 20000.0, 0.0, fz}).fx_n / fz);
  return best;
}

// Largest side force over Fz on a slip-angle scan of one sign at κ = 0 (sign = +1: α > 0, where
// the ISO side force is negative; its magnitude is returned).
double ScannedLateralPeak(const PacejkaTire& t, double fz, double sign) {
  double best = 0.0;
  for (int i = 0; i <= 20000; ++i) {
    best = std::max(best, std::abs(t.Force({0.0, sign * 0.6 * i / 20000.0, fz}).fy_n) / fz);
  }
  return best;
}

std::string RefusedKey(const PacejkaDef& d) {
  try {
    PacejkaTire t(d);
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "";
}

TEST(PacejkaTire, PeaksAtOnePointTwoOneAtNominalLoadOnDry) {
  const PacejkaTire t;
  // With C = pCx1 > 1 the sine reaches 1, so the peak of D sin(C atan(·)) is D = pDx1 Fz0.
  EXPECT_NEAR(t.MuMax(), 1.210, 1e-12);
  EXPECT_NEAR(ScannedLongitudinalPeak(t, kFz0), 1.210, 1e-9);
}

TEST(PacejkaTire, OptimalSlipIsWhereTheSineArgumentReachesHalfPi) {
  const PacejkaTire t;
  const PacejkaCoefficients c;
  // C atan(φ(λ*)) = π/2 with φ(λ) = Bλ − E(Bλ − atan Bλ), B = pKx1/(pCx1 pDx1), E = pEx1.
  const double b = c.pkx1 / (c.pcx1 * c.pdx1), e = c.pex1;
  const double x = b * t.OptimalSlip();
  EXPECT_NEAR(c.pcx1 * std::atan(x - e * (x - std::atan(x))), std::numbers::pi / 2, 1e-7);
  EXPECT_NEAR(t.OptimalSlip(), 0.1453, 5e-5);
  EXPECT_NEAR(t.MuSlope(t.OptimalSlip()), 0.0, 1e-6);
}

TEST(PacejkaTire, MuIsOddZeroAtZeroAndItsSlopeMatchesAFiniteDifference) {
  const PacejkaTire t;
  EXPECT_EQ(t.Mu(0.0), 0.0);
  for (double s : {0.005, 0.05, 0.1453, 0.3, 0.9}) {
    EXPECT_EQ(t.Mu(-s), -t.Mu(s));
    const double fd = (t.Mu(s + 1e-6) - t.Mu(s - 1e-6)) / 2e-6;
    EXPECT_NEAR(t.MuSlope(s), fd, 1e-6 * std::max(1.0, std::abs(fd))) << s;
  }
  // The initial slope is the slip stiffness over the load: pKx1.
  EXPECT_NEAR(t.MuSlope(0.0), PacejkaCoefficients{}.pkx1, 1e-12);
}

TEST(PacejkaTire, SymmetricTyreAtNominalLoadAndZeroSlipAngleGivesFz0TimesMu) {
  const PacejkaTire t(Symmetric());
  for (double k : {-1.0, -0.2, -0.01, 0.0, 0.02, 0.1453, 0.5, 1.0}) {
    const TireForce f = t.Force({k, 0.0, kFz0});
    EXPECT_NEAR(f.fx_n, kFz0 * t.Mu(k), 1e-12 * kFz0) << k;
    EXPECT_EQ(f.fy_n, 0.0) << k;
  }
}

TEST(PacejkaTire, PublishedShiftsMoveTheForceFromMuByAtMostTheSlipStiffnessTimesTheShift) {
  const PacejkaTire t;
  const PacejkaCoefficients c;
  double largest = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    const double k = i / 1000.0;
    largest = std::max(largest, std::abs(t.Force({k, 0.0, kFz0}).fx_n / kFz0 - t.Mu(k)));
  }
  // Mean-value bound: the curve is shifted by pHx1 in κ and its slope is at most pKx1.
  EXPECT_LE(largest, c.pkx1 * std::abs(c.phx1) * (1.0 + 1e-9));
  EXPECT_GT(largest, 0.5 * c.pkx1 * std::abs(c.phx1));  // the shift is real (0.043 at κ = 0)
}

TEST(PacejkaTire, LongitudinalForceIsOddInSlipUpToTheHorizontalShift) {
  const PacejkaTire published, symmetric(Symmetric());
  const PacejkaCoefficients c;
  for (int i = 1; i <= 100; ++i) {
    const double k = i / 100.0;
    // F(κ + s) + F(−κ + s) = F(κ + s) − F(κ − s) for an odd F, bounded by 2|s| · max F'.
    const double asym =
        published.Force({k, 0.0, kFz0}).fx_n + published.Force({-k, 0.0, kFz0}).fx_n;
    EXPECT_LE(std::abs(asym), 2.0 * std::abs(c.phx1) * c.pkx1 * kFz0) << k;
    EXPECT_EQ(symmetric.Force({-k, 0.0, kFz0}).fx_n, -symmetric.Force({k, 0.0, kFz0}).fx_n) << k;
  }
}

TEST(PacejkaTire, BrakesBackwardsAndPushesAgainstAPositiveSlipAngle) {
  const PacejkaTire t(Symmetric());
  EXPECT_GT(t.Force({0.1, 0.0, kFz0}).fx_n, 0.0);   // braking slip: force backwards
  EXPECT_LT(t.Force({-0.1, 0.0, kFz0}).fx_n, 0.0);  // driving slip: forwards
  EXPECT_LT(t.Force({0.0, 0.05, kFz0}).fy_n, 0.0);  // sliding left: force to the right
  EXPECT_GT(t.Force({0.0, -0.05, kFz0}).fy_n, 0.0);
  EXPECT_EQ(t.Force({0.1, 0.05, kFz0}).mz_nm, 0.0);  // no self-aligning moment modelled
}

TEST(PacejkaTire, PeakLateralFrictionAtNominalLoadIsPlausibleAndShiftedByPlySteer) {
  const PacejkaTire published, symmetric(Symmetric());
  const PacejkaCoefficients c;
  // Peak |Fy| = |Dy| = |pDy1| Fz0; the vertical shift SVy = pVy1 Fz0 adds on one side.
  EXPECT_NEAR(ScannedLateralPeak(symmetric, kFz0, +1.0), 0.990, 1e-6);
  EXPECT_NEAR(ScannedLateralPeak(published, kFz0, -1.0), std::abs(c.pdy1) + c.pvy1, 1e-6);
  EXPECT_NEAR(ScannedLateralPeak(published, kFz0, +1.0), std::abs(c.pdy1) - c.pvy1, 1e-6);
  for (double sign : {-1.0, 1.0}) {
    const double peak = ScannedLateralPeak(published, kFz0, sign);
    EXPECT_GT(peak, 0.9);
    EXPECT_LT(peak, 1.1);
  }
}

TEST(PacejkaTire, PeakFrictionFallsAsLoadRises) {
  const PacejkaTire t;
  const PacejkaCoefficients c;
  double previous_x = 10.0, previous_y = 10.0;
  for (double fz : {1000.0, 2000.0, 4000.0, 6000.0, 8000.0, 11000.0}) {
    const double dfz = (fz - kFz0) / kFz0;
    const double mux = ScannedLongitudinalPeak(t, fz);
    EXPECT_NEAR(mux, c.pdx1 + c.pdx2 * dfz, 1e-6) << fz;  // the peak is D/Fz
    const double muy = ScannedLateralPeak(t, fz, -1.0);
    // α < 0 side: |Dy|/Fz plus the vertical shift SVy/Fz.
    EXPECT_NEAR(muy, std::abs(c.pdy1 + c.pdy2 * dfz) + c.pvy1 + c.pvy2 * dfz, 1e-6) << fz;
    EXPECT_LT(mux, previous_x) << fz;
    EXPECT_LT(muy, previous_y) << fz;
    previous_x = mux;
    previous_y = muy;
  }
}

TEST(PacejkaTire, CombinedSlipReducesTheBrakingForceAsTheSlipAngleGrows) {
  for (const PacejkaTire& t : {PacejkaTire(), PacejkaTire(Symmetric())}) {
    for (double k : {0.05, 0.1453, 0.5, 1.0}) {
      for (double sign : {-1.0, 1.0}) {
        double previous = t.Force({k, sign * 0.01, kFz0}).fx_n;
        for (double a : {0.02, 0.05, 0.1, 0.2, 0.4, 0.8}) {
          const double fx = t.Force({k, sign * a, kFz0}).fx_n;
          EXPECT_LT(fx, previous) << "kappa " << k << " alpha " << sign * a;
          EXPECT_GE(fx, 0.0);
          previous = fx;
        }
      }
    }
  }
}

TEST(PacejkaTire, CombinedSlipReducesTheSideForceAsTheBrakingSlipGrows) {
  const PacejkaTire published, symmetric(Symmetric());
  for (double a : {-0.1, -0.05, 0.05, 0.1}) {
    // Symmetric: Gyκ falls from 1 at κ = 0. Published: rHy1 and SVyκ lift |Fy| by up to 2 % at
    // small braking slip on α > 0 before the fall, so the scan starts at κ = 0.05 there.
    double prev_sym = std::abs(symmetric.Force({0.0, a, kFz0}).fy_n);
    double prev_pub = std::abs(published.Force({0.05, a, kFz0}).fy_n);
    for (double k : {0.1, 0.2, 0.3, 0.5, 0.8, 1.0}) {
      const double sym = std::abs(symmetric.Force({k, a, kFz0}).fy_n);
      const double pub = std::abs(published.Force({k, a, kFz0}).fy_n);
      EXPECT_LT(sym, prev_sym) << "alpha " << a << " kappa " << k;
      EXPECT_LT(pub, prev_pub) << "alpha " << a << " kappa " << k;
      prev_sym = sym;
      prev_pub = pub;
    }
  }
}

TEST(PacejkaTire, SurfaceScaleMultipliesThePeaks) {
  const double wet = *SurfaceMuScale("wet_asphalt");
  EXPECT_NEAR(wet, 0.80 / 1.17, 0.01);  // the Burckhardt presets' μmax ratio
  PacejkaDef d = Symmetric();
  d.mu_scale = wet;
  const PacejkaTire t(d), dry(Symmetric());
  EXPECT_NEAR(t.MuMax(), wet * dry.MuMax(), 1e-12);
  EXPECT_NEAR(ScannedLongitudinalPeak(t, kFz0), wet * 1.210, 1e-8);
  EXPECT_NEAR(ScannedLateralPeak(t, kFz0, 1.0), wet * 0.990, 1e-6);
  // λμ scales the friction, not the slip stiffness: the slope at zero slip is unchanged, so the
  // peak moves to a smaller slip.
  EXPECT_NEAR(t.MuSlope(0.0), dry.MuSlope(0.0), 1e-9);
  EXPECT_LT(t.OptimalSlip(), dry.OptimalSlip());
}

TEST(PacejkaTire, ThetaScalesThePeakLikeTheSurface) {
  PacejkaDef a, b;
  a.theta = 0.8;
  b.mu_scale = 0.8;
  EXPECT_NEAR(PacejkaTire(a).MuMax(), 0.8 * 1.210, 1e-12);
  EXPECT_EQ(PacejkaTire(a).Force({0.1, 0.05, 5000.0}).fx_n,
            PacejkaTire(b).Force({0.1, 0.05, 5000.0}).fx_n);
  EXPECT_EQ(PacejkaTire(a).theta(), 0.8);
}

TEST(PacejkaTire, AMirroredTyreCancelsTheResidualSideForceOfItsPartner) {
  PacejkaDef m;
  m.mirrored = true;
  const PacejkaTire left, right(m);
  for (double k : {0.0, 0.1, 0.5}) {
    const TireForce l = left.Force({k, 0.0, kFz0}), r = right.Force({k, 0.0, kFz0});
    EXPECT_NE(l.fy_n, 0.0);  // ply-steer, conicity and SVyκ
    EXPECT_EQ(l.fy_n + r.fy_n, 0.0);
    EXPECT_EQ(l.fx_n, r.fx_n);
  }
}

TEST(PacejkaTire, HoldsFrictionAboveTheMaximumLoadAndGivesNothingWithoutLoad) {
  const PacejkaTire t;
  const double fz_max = PacejkaDef{}.fz_max_n;
  const TireForce at = t.Force({0.2, 0.1, fz_max}), twice = t.Force({0.2, 0.1, 2.0 * fz_max});
  EXPECT_NEAR(twice.fx_n, 2.0 * at.fx_n, 1e-9 * std::abs(at.fx_n));
  EXPECT_NEAR(twice.fy_n, 2.0 * at.fy_n, 1e-9 * std::abs(at.fy_n));
  const TireForce none = t.Force({0.2, 0.1, 0.0});
  EXPECT_EQ(none.fx_n, 0.0);
  EXPECT_EQ(none.fy_n, 0.0);
}

TEST(PacejkaTire, SymmetricTyreStaysInsideItsPeakFrictionCircleOverTheSlipGrid) {
  // Not guaranteed by the Magic Formula's weighting functions, so checked: over κ ∈ [−1, 1],
  // α ∈ [−π/2, π/2] the combined force of the shift-free tyre never exceeds Fz μx,peak.
  const PacejkaTire t(Symmetric());
  double largest = 0.0;
  for (int i = -100; i <= 100; ++i) {
    for (int j = -90; j <= 90; ++j) {
      const TireForce f = t.Force({i / 100.0, j / 90.0 * std::numbers::pi / 2, kFz0});
      largest = std::max(largest, std::hypot(f.fx_n, f.fy_n) / kFz0);
    }
  }
  EXPECT_LE(largest, 1.210 * (1.0 + 1e-12));
}

TEST(PacejkaTire, HoldsTheBrakingForceAtZeroWhereTheCombinedWeightWouldTurnNegative) {
  // Gxα = cos(rCx1 atan(Bxα α)) with rCx1 = 1.092 crosses zero where atan(Bxα α) = π/(2 rCx1);
  // at κ = 0.1, Bxα = rBx1 cos(atan(rBx2 κ)) (symmetric tyre: no shift).
  const PacejkaTire t(Symmetric());
  const PacejkaCoefficients c;
  const double bxa = c.rbx1 * std::cos(std::atan(c.rbx2 * -0.1));
  const double alpha0 = std::tan(std::numbers::pi / (2.0 * c.rcx1)) / bxa;
  EXPECT_GT(t.Force({0.1, alpha0 - 0.01, kFz0}).fx_n, 0.0);
  for (double a : {alpha0 + 0.01, 1.2, 1.5}) EXPECT_EQ(t.Force({0.1, a, kFz0}).fx_n, 0.0) << a;
}

TEST(PacejkaTire, RefusesNonsenseCoefficientsNamingTheKey) {
  PacejkaDef d;
  EXPECT_EQ(RefusedKey(d), "");
  d = {};
  d.c.fz0_n = 0.0;
  EXPECT_EQ(RefusedKey(d), "tire.fz0_n");
  d = {};
  d.c.pcx1 = 2.5;  // the sine would turn negative past its peak
  EXPECT_EQ(RefusedKey(d), "tire.pcx1");
  d = {};
  d.c.pky1 = 14.95;  // SAE-signed cornering stiffness in an ISO table
  EXPECT_EQ(RefusedKey(d), "tire.pky1");
  d = {};
  d.c.pdx2 = -0.7;  // μx = 1.21 − 0.7 dfz < 0 at 12 kN
  EXPECT_EQ(RefusedKey(d), "tire.pdx1");
  d = {};
  d.c.pdx1 = 2.4;  // a peak above kMaxPeakFriction
  EXPECT_EQ(RefusedKey(d), "tire.pdx1");
  d = {};
  d.mu_scale = 1.8;
  EXPECT_EQ(RefusedKey(d), "tire.mu_scale");
  d = {};
  d.theta = 1.8;
  EXPECT_EQ(RefusedKey(d), "tire.theta");
  d = {};
  d.fz_max_n = 3000.0;
  EXPECT_EQ(RefusedKey(d), "tire.fz_max_n");
  d = {};
  d.c.rvy6 = NAN;
  EXPECT_EQ(RefusedKey(d), "tire.rvy6");
}

}  // namespace
}  // namespace brakelab
