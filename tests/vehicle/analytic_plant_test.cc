#include "brakelab/vehicle/analytic_plant.h"

#include <gtest/gtest.h>

#include "brakelab/tests/support/braking_fixture.h"

namespace brakelab {
namespace {

using testing::Brake;
using testing::FreeRoll;
using testing::PresetRoad;
using testing::Which;

TEST(AnalyticPlant, HoldsSpeedExactlyWithoutBrakeFromFreeRolling) {
  const auto o = FreeRoll(Which::kAnalytic, 5.0);
  EXPECT_FALSE(o.result.summary.stopped);
  for (const auto& row : QuarterRows(o.result.trace)) {
    EXPECT_EQ(row.v_mps, 20.0);
    EXPECT_EQ(row.slip, 0.0);
  }
}

TEST(AnalyticPlant, StopsALockedWheelInTheSlidingFrictionClosedFormDistance) {
  const auto o = Brake(Which::kAnalytic, MakeLockBrake({3000.0}));
  const double mu1 = PresetRoad().TireAt(0).Mu(1.0);
  const double closed = (20.0 * 20.0 - 0.5 * 0.5) / (2 * 9.8 * mu1);
  EXPECT_TRUE(o.result.summary.wheel_locked);
  EXPECT_LT(testing::RelErr(o.result.summary.stopping_distance_m, closed), 0.01);
}

TEST(AnalyticPlant, NeverSpinsTheWheelBackwardsUnderFullBrake) {
  const auto o = Brake(Which::kAnalytic, MakeLockBrake({3000.0}));
  for (const auto& row : QuarterRows(o.result.trace)) EXPECT_GE(row.omega_radps, 0.0);
}

TEST(AnalyticPlant, ClosesTheEnergyLedgerToIntegratorPrecision) {
  const auto o = Brake(Which::kAnalytic, MakeConstantBrake({1000.0}));
  const auto& l = o.result.ledger;
  const double lost = o.start.mechanical_energy_j - l.mechanical_energy_j;
  EXPECT_NEAR(lost, l.brake_work_j + l.slip_work_j, 1e-8 * lost);
}

TEST(AnalyticPlant, ClosesTheImpulseLedger) {
  const auto o = Brake(Which::kAnalytic, MakeConstantBrake({1000.0}));
  const auto& l = o.result.ledger;
  EXPECT_NEAR(o.start.momentum_nsx - l.momentum_nsx, l.tire_impulse_ns, 1e-9 * l.tire_impulse_ns);
}

TEST(AnalyticPlant, ConvergesAtFourthOrderInTheStep) {
  // Distance travelled in a fixed 1 s of smooth constant-torque braking, at h, h/2, h/4.
  auto distance_at_1s = [](double h) {
    RunDef run;
    run.max_time_s = 1.0;
    run.output_period_s = h;
    return Brake(Which::kAnalytic, MakeConstantBrake({800.0}), {}, PresetRoad(), h, run)
        .result.summary.stopping_distance_m;
  };
  const double d1 = distance_at_1s(2e-3), d2 = distance_at_1s(1e-3), d3 = distance_at_1s(5e-4);
  const double order = std::log2(std::abs(d1 - d2) / std::abs(d2 - d3));
  EXPECT_GT(order, 3.5);
}

}  // namespace
}  // namespace brakelab
