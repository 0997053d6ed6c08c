// The pass criteria of a regulation test (regulation/criteria.h), criterion by criterion.
#include "brakelab/regulation/criteria.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace brakelab {
namespace {

TEST(RegtestCriteria, MaxAbsLateralOffsetIsTheLargestExcursionEitherSide) {
  TraceTable t;
  t.columns = {"t_s", "y_m"};
  t.values = {0.0, 0.2, 0.1, -1.3, 0.2, 0.5};
  EXPECT_DOUBLE_EQ(MaxAbsLateralOffset(t), 1.3);
}

// The criteria a test sets and the measurement of its run; Check() is the verdict of the one
// criterion set.
class RegtestCriteriaTest : public ::testing::Test {
 protected:
  RegtestCheck Check() const {
    const std::vector<RegtestCheck> checks = EvaluateCriteria(c, m);
    EXPECT_EQ(checks.size(), 1u);
    return checks.empty() ? RegtestCheck{} : checks[0];
  }

  RegtestCriteria c;
  RegtestMeasurement m;
};

TEST_F(RegtestCriteriaTest, NoLockFailsNamingTheLockedWheel) {
  c.no_lock_wheels = {"fl", "rl"};
  m.wheel_locked = {{"fl", false}, {"fr", true}, {"rl", true}, {"rr", false}};
  EXPECT_FALSE(Check().pass);
  EXPECT_EQ(Check().measured, "rl locked");
  EXPECT_EQ(Check().limit, "fl, rl unlocked");
}

TEST_F(RegtestCriteriaTest, NoLockPassesWhenOnlyAnUnlistedWheelLocks) {
  c.no_lock_wheels = {"fl", "rl"};
  m.wheel_locked = {{"fl", false}, {"fr", true}, {"rl", false}, {"rr", true}};
  EXPECT_TRUE(Check().pass);
  EXPECT_EQ(Check().measured, "none locked");
}

TEST_F(RegtestCriteriaTest, NoLockFailsForAWheelTheRunDoesNotHave) {
  c.no_lock_wheels = {"fl"};
  m.wheel_locked = {{"wheel", false}};
  EXPECT_FALSE(Check().pass);
  EXPECT_EQ(Check().measured, "no wheel fl");
}

TEST_F(RegtestCriteriaTest, StoppingDistanceIsAnInclusiveUpperBound) {
  c.max_stopping_distance_m = 70.0;
  m.stopped = true;
  m.stopping_distance_m = 70.0;
  EXPECT_TRUE(Check().pass);
  m.stopping_distance_m = 70.001;
  EXPECT_FALSE(Check().pass);
}

TEST_F(RegtestCriteriaTest, ARunThatDidNotStopFailsTheDistance) {
  c.max_stopping_distance_m = 70.0;
  m.stopped = false;
  m.stopping_distance_m = 10.0;  // where max_time_s ended it
  EXPECT_FALSE(Check().pass);
  EXPECT_EQ(Check().measured, "did not stop");
}

TEST_F(RegtestCriteriaTest, LateralOffsetFailsPastTheLaneHalfWidth) {
  c.max_abs_lateral_offset_m = 1.75;
  m.max_abs_lateral_offset_m = 1.76;
  EXPECT_FALSE(Check().pass);
  m.max_abs_lateral_offset_m = 1.2;
  EXPECT_TRUE(Check().pass);
}

TEST_F(RegtestCriteriaTest, AdhesionUtilisationPassesAtTheBoundAndFailsWhenNotMeasured) {
  c.min_adhesion_utilisation = 0.75;
  m.adhesion_utilisation = 0.75;
  EXPECT_TRUE(Check().pass);
  m.adhesion_utilisation = 0.7499;
  EXPECT_FALSE(Check().pass);
  m.adhesion_utilisation = std::nan("");
  EXPECT_FALSE(Check().pass);
  EXPECT_EQ(Check().measured, "ε not measured");
}

TEST_F(RegtestCriteriaTest, ACarRunThatOverturnedFailsOnItsWheels) {
  m.end_reason = "overturned";
  m.air_time_s = {{"fl", 0.0}, {"fr", 0.0}, {"rl", 0.4}, {"rr", 0.4}};
  EXPECT_EQ(Check().criterion, "on_wheels");
  EXPECT_FALSE(Check().pass);
  EXPECT_EQ(Check().measured, "overturned");
}

TEST_F(RegtestCriteriaTest, ACarRunWithALiftedWheelFailsOnItsWheelsNamingIt) {
  m.end_reason = "stopped";
  m.air_time_s = {{"fl", 0.0}, {"fr", 0.0}, {"rl", 0.8}, {"rr", 0.75}};
  EXPECT_FALSE(Check().pass);
  EXPECT_EQ(Check().measured, "rl, rr lifted (0.80 s)");
  m.air_time_s = {{"fl", 0.0}, {"fr", 0.0}, {"rl", 0.0}, {"rr", 0.0}};
  EXPECT_TRUE(Check().pass);
  EXPECT_EQ(Check().measured, "on 4 wheels");
}

TEST_F(RegtestCriteriaTest, AQuarterCarRunHasNoOnTheWheelsCheck) {
  c.max_stopping_distance_m = 70.0;
  m.stopped = true;
  EXPECT_EQ(Check().criterion, "max_stopping_distance_m");
}

TEST_F(RegtestCriteriaTest, EveryCriterionSetIsCheckedInOrder) {
  c.no_lock_wheels = {"wheel"};
  c.max_stopping_distance_m = 1.0;
  c.max_abs_lateral_offset_m = 1.0;
  c.min_adhesion_utilisation = 0.75;
  const auto checks = EvaluateCriteria(c, m);
  ASSERT_EQ(checks.size(), 4u);
  EXPECT_EQ(checks[0].criterion, "no_lock");
  EXPECT_EQ(checks[1].criterion, "max_stopping_distance_m");
  EXPECT_EQ(checks[2].criterion, "max_abs_lateral_offset_m");
  EXPECT_EQ(checks[3].criterion, "min_adhesion_utilisation");
}

}  // namespace
}  // namespace brakelab
