#include "brakelab/tire/tabulated_tire.h"

#include <gtest/gtest.h>

#include <string>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

TabulatedTire Table() { return TabulatedTire({{0.0, 0.1, 0.2, 1.0}, {0.0, 0.8, 1.0, 0.7}, 1.0}); }

TEST(TabulatedTire, InterpolatesLinearlyBetweenPoints) {
  EXPECT_DOUBLE_EQ(Table().Mu(0.05), 0.4);
  EXPECT_DOUBLE_EQ(Table().Mu(0.15), 0.9);
  EXPECT_DOUBLE_EQ(Table().Mu(0.6), 0.85);
}

TEST(TabulatedTire, FindsThePeakAtAKnot) {
  EXPECT_DOUBLE_EQ(Table().OptimalSlip(), 0.2);
  EXPECT_DOUBLE_EQ(Table().MuMax(), 1.0);
}

TEST(TabulatedTire, IsOddInSlipAndZeroAtZero) {
  EXPECT_EQ(Table().Mu(0.0), 0.0);
  EXPECT_EQ(Table().Mu(-0.15), -Table().Mu(0.15));
}

TEST(TabulatedTire, RefusesNonIncreasingSlipPoints) {
  EXPECT_THROW(TabulatedTire({{0.0, 0.2, 0.1}, {0.0, 0.5, 0.6}, 1.0}), ConfigError);
}

TEST(TabulatedTire, RefusesMismatchedTableLengths) {
  EXPECT_THROW(TabulatedTire({{0.0, 0.2}, {0.0}, 1.0}), ConfigError);
}

std::string RefusedKey(const TabulatedDef& d) {
  try {
    TabulatedTire t(d);
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "";
}

TEST(TabulatedTire, RefusesNegativeFriction) {
  EXPECT_EQ(RefusedKey({{0.0, 0.1, 1.0}, {0.0, 0.9, -0.1}, 1.0}), "tire.mu");
  EXPECT_EQ(RefusedKey({{0.0, 0.1, 1.0}, {0.0, 0.9, 0.0}, 1.0}), "");
}

TEST(TabulatedTire, RefusesAPeakFrictionAboveTheBound) {
  EXPECT_EQ(RefusedKey({{0.0, 0.1, 1.0}, {0.0, 2.5, 2.0}, 1.0}), "tire.mu");
  EXPECT_EQ(RefusedKey({{0.0, 0.1, 1.0}, {0.0, 1.2, 1.0}, 1.6}), "");
  EXPECT_EQ(RefusedKey({{0.0, 0.1, 1.0}, {0.0, 1.2, 1.0}, 1.7}), "tire.theta");
}

}  // namespace
}  // namespace brakelab
