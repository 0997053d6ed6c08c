#include "brakelab/controller/actuator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

// A torque brake (the hydraulic one has its own tests).
ActuatorDef Def(double max_torque_nm, double rate_limit_nmps, double lag_s) {
  ActuatorDef d;
  d.max_torque_nm = max_torque_nm;
  d.rate_limit_nmps = rate_limit_nmps;
  d.lag_time_constant_s = lag_s;
  return d;
}

TEST(BrakeActuator, SaturatesCommandsToZeroAndMaxTorque) {
  BrakeActuator a(Def(3000.0, 0.0, 0.0));
  EXPECT_EQ(a.Advance(5000.0, 1e-4), 3000.0);
  EXPECT_EQ(a.Advance(-10.0, 1e-4), 0.0);
  EXPECT_EQ(a.Advance(1234.5, 1e-4), 1234.5);
}

TEST(BrakeActuator, TreatsNonFiniteCommandAsNoBraking) {
  BrakeActuator a(Def(3000.0, 0.0, 0.0));
  EXPECT_EQ(a.Advance(std::numeric_limits<double>::quiet_NaN(), 1e-4), 0.0);
}

TEST(BrakeActuator, FirstOrderLagFollowsExponentialClosedForm) {
  const double tau = 0.02, h = 1e-4;
  BrakeActuator a(Def(3000.0, 0.0, tau));
  double t = 0.0, tb = 0.0;
  for (int i = 0; i < 200; ++i) {
    tb = a.Advance(1000.0, h);
    t += h;
  }
  EXPECT_NEAR(tb, 1000.0 * (1.0 - std::exp(-t / tau)), 1e-9);
}

TEST(BrakeActuator, RateLimitBoundsTheTorqueSlope) {
  BrakeActuator a(Def(3000.0, 1e5, 0.0));
  EXPECT_NEAR(a.Advance(3000.0, 1e-3), 100.0, 1e-12);
  EXPECT_NEAR(a.Advance(3000.0, 1e-3), 200.0, 1e-12);
}

TEST(BrakeActuator, RefusesNonPositiveMaxTorqueNamingTheKey) {
  try {
    BrakeActuator a(Def(0.0, 0.0, 0.0));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "brake.max_torque_nm");
  }
}

}  // namespace
}  // namespace brakelab
