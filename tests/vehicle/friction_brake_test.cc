// StepFrictionBrake (vehicle/friction_brake.h): the implicit friction brake both Bullet wheels
// step their spin with (docs/design.md §4).
#include "brakelab/vehicle/friction_brake.h"

#include <gtest/gtest.h>

#include <cmath>

namespace brakelab {
namespace {

TEST(FrictionBrake, HoldsAWheelItCanStopAtExactlyZeroWithTheTorqueThatTakes) {
  // J ω / h = 0.65 · 2 / 1e-4 = 13 000 N·m ≤ 20 000 N·m of capacity.
  const FrictionBrakeStep s = StepFrictionBrake(2.0, 0.65, 20000.0, 1e-4);
  EXPECT_EQ(s.omega_next, 0.0);
  EXPECT_DOUBLE_EQ(s.brake_nm, 13000.0);
}

TEST(FrictionBrake, DeliversItsWholeCapacityAgainstASpinItCannotStop) {
  const FrictionBrakeStep s = StepFrictionBrake(60.0, 0.65, 1000.0, 1e-4);
  EXPECT_EQ(s.brake_nm, 1000.0);
  EXPECT_DOUBLE_EQ(s.omega_next, 60.0 - 1000.0 * 1e-4 / 0.65);
}

TEST(FrictionBrake, NeverDrivesTheWheelThroughZeroInEitherDirection) {
  for (double omega : {-50.0, -1e-3, 1e-3, 50.0}) {
    for (double cap : {0.0, 10.0, 1e3, 1e6}) {
      const FrictionBrakeStep s = StepFrictionBrake(omega, 0.65, cap, 1e-4);
      EXPECT_GE(s.omega_next * omega, 0.0) << omega << " rad/s, " << cap << " N·m";
      EXPECT_LE(std::abs(s.brake_nm), cap) << omega << " rad/s, " << cap << " N·m";
    }
  }
}

}  // namespace
}  // namespace brakelab
