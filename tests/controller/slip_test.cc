#include "brakelab/controller/slip.h"

#include <gtest/gtest.h>

namespace brakelab {
namespace {

TEST(BrakingSlip, IsExactlyOneMinusOmegaROverVAboveTheFloor) {
  EXPECT_DOUBLE_EQ(BrakingSlip(20.0, 50.0, 0.33), 1.0 - 50.0 * 0.33 / 20.0);
}

TEST(BrakingSlip, IsOneForALockedWheelAndZeroForFreeRolling) {
  EXPECT_DOUBLE_EQ(BrakingSlip(10.0, 0.0, 0.33), 1.0);
  EXPECT_DOUBLE_EQ(BrakingSlip(10.0, 10.0 / 0.33, 0.33), 0.0);
}

TEST(BrakingSlip, StaysFiniteAndHoldsTheDenominatorBelowTheSpeedFloor) {
  EXPECT_DOUBLE_EQ(BrakingSlip(0.0, 0.0, 0.33, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(BrakingSlip(0.5, 0.0, 0.33, 1.0), 0.5);
}

}  // namespace
}  // namespace brakelab
