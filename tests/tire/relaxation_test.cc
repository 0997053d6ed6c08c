#include "brakelab/tire/relaxation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "brakelab/common/config_error.h"
#include "brakelab/controller/slip.h"

namespace brakelab {
namespace {

constexpr double kSigma = 0.2;  // RelaxationDef default σκ

// Runs a wheel at constant velocities over distance_m of travel in steps of step_s.
SlipRelaxation Rolled(const WheelVelocity& v, double distance_m, double step_s,
                      SlipRelaxation r = SlipRelaxation()) {
  const int n = static_cast<int>(std::lround(distance_m / (std::abs(v.vx_mps) * step_s)));
  for (int i = 0; i < n; ++i) r.Step(v, step_s);
  return r;
}

TEST(SlipRelaxation, LockedWheelReadsSlipOneAtWalkingSpeedAfterAFewRelaxationLengths) {
  const WheelVelocity locked{0.3, 0.0, 0.0};
  // controller/slip.h's floored slip reads only v / v_floor = 0.3 here.
  EXPECT_NEAR(BrakingSlip(0.3, 0.0, 0.3), 0.3, 1e-15);
  EXPECT_NEAR(Rolled(locked, 3 * kSigma, 1e-3).slip_ratio(), 1.0 - std::exp(-3.0), 1e-12);
  EXPECT_GT(Rolled(locked, 15 * kSigma, 1e-3).slip_ratio(), 1.0 - 1e-6);
  EXPECT_LE(Rolled(locked, 15 * kSigma, 1e-3).slip_ratio(), 1.0);
}

TEST(SlipRelaxation, RelaxesOverDistanceTheSameWayAtEverySpeed) {
  for (double v : {0.05, 0.3, 3.0, 30.0}) {
    for (double d : {0.1, 0.2, 0.6}) {
      // Exponential in distance travelled: κ' = 1 − e^(−d/σκ) from κ' = 0.
      EXPECT_NEAR(Rolled({v, 0.0, 0.0}, d, 1e-4 / v).slip_ratio(), 1.0 - std::exp(-d / kSigma),
                  1e-9)
          << v << " " << d;
    }
  }
}

TEST(SlipRelaxation, RollingWheelSettlesOnTheKinematicSlip) {
  for (double v : {0.4, 5.0, 20.0}) {
    const WheelVelocity w{v, 0.07 * v, 0.9 * v};
    const SlipRelaxation r = Rolled(w, 40 * 0.3, 1e-3);
    EXPECT_NEAR(r.slip_ratio(), (v - 0.9 * v) / v, 1e-12) << v;
    EXPECT_NEAR(r.slip_angle_rad(), std::atan2(0.07 * v, v), 1e-12) << v;
  }
}

TEST(SlipRelaxation, LateralStateFollowsTheFirstOrderClosedForm) {
  // σα dz/dt + |vx| z = vy from z = 0: z = (vy/|vx|)(1 − e^(−|vx| t/σα)), α' = atan z.
  const double vx = 10.0, vy = 1.5, sigma = RelaxationDef{}.lateral_m;
  SlipRelaxation r;
  for (int i = 1; i <= 40; ++i) {
    r.Step({vx, vy, vx}, 1e-3);
    const double z = vy / vx * (1.0 - std::exp(-vx * i * 1e-3 / sigma));
    EXPECT_NEAR(r.slip_angle_rad(), std::atan(z), 1e-12) << i;
    EXPECT_EQ(r.slip_ratio(), 0.0);  // a free-rolling wheel has no braking slip
  }
}

TEST(SlipRelaxation, StaysBoundedAndNeverOvershootsForStepsFarLongerThanTheRelaxationTime) {
  // h |vx| / σκ = 0.05 · 40 / 0.2 = 10: explicit Euler would multiply the error by −9 per step.
  const double v = 40.0, h = 0.05;
  for (double target : {0.15, 1.0, -0.3}) {
    for (double start : {0.0, 1.0}) {
      SlipRelaxation r;
      r.Reset(start, 0.0);
      double previous = start;
      for (int i = 0; i < 20; ++i) {
        r.Step({v, 0.0, (1.0 - target) * v}, h);
        const double k = r.slip_ratio();
        EXPECT_LE(std::abs(k - target), std::abs(previous - target)) << i;  // monotone
        EXPECT_LE(std::min(start, target), k);                              // no overshoot
        EXPECT_LE(k, std::max(start, target));
        previous = k;
      }
      EXPECT_NEAR(previous, target, 1e-12);
    }
  }
}

TEST(SlipRelaxation, OneLongStepEqualsManyShortStepsUnderConstantVelocities) {
  const WheelVelocity w{12.0, -0.8, 9.5};
  SlipRelaxation one, many;
  one.Step(w, 0.02);
  for (int i = 0; i < 1000; ++i) many.Step(w, 0.02 / 1000);
  EXPECT_NEAR(one.slip_ratio(), many.slip_ratio(), 1e-12);
  EXPECT_NEAR(one.slip_angle_rad(), many.slip_angle_rad(), 1e-12);
}

TEST(SlipRelaxation, AtStandstillTheStatesIntegrateTheSlipVelocityWithoutASpeedFloor) {
  SlipRelaxation r;
  r.Reset(0.5, 0.0);
  r.Step({0.0, 0.0, 0.0}, 0.1);  // nothing slides: the deflection holds
  EXPECT_EQ(r.slip_ratio(), 0.5);
  r.Step({0.0, 0.02, -0.01}, 0.1);  // σ dκ'/dt = −ωR, σα dz/dt = vy
  EXPECT_NEAR(r.slip_ratio(), 0.5 + 0.01 * 0.1 / kSigma, 1e-15);
  EXPECT_NEAR(std::tan(r.slip_angle_rad()), 0.02 * 0.1 / RelaxationDef{}.lateral_m, 1e-15);
}

TEST(SlipRelaxation, HandsTheRelaxedSlipToTheTireWithItsLoad) {
  SlipRelaxation r;
  r.Reset(0.12, 0.04);
  const TireSlip s = r.Slip(3200.0);
  EXPECT_EQ(s.slip_ratio, 0.12);
  EXPECT_NEAR(s.slip_angle_rad, 0.04, 1e-15);
  EXPECT_EQ(s.fz_n, 3200.0);
}

TEST(SlipRelaxation, RefusesNonPositiveRelaxationLengthsAndNegativeSteps) {
  try {
    SlipRelaxation r({0.0, 0.3});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "tire.relaxation_longitudinal_m");
  }
  try {
    SlipRelaxation r({0.2, -1.0});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "tire.relaxation_lateral_m");
  }
  SlipRelaxation r;
  EXPECT_THROW(r.Step({1.0, 0.0, 0.0}, -1e-3), std::invalid_argument);
}

}  // namespace
}  // namespace brakelab
