// Invariants of the Bullet plant: impulse, energy, normal load, determinism, free rolling.
#include <gtest/gtest.h>

#include <cmath>

#include "brakelab/tests/support/braking_fixture.h"

namespace brakelab {
namespace {

using testing::Brake;
using testing::FreeRoll;
using testing::PresetRoad;
using testing::Which;

TEST(BulletPlant, HoldsSpeedAndZeroSlipWithoutBrake) {
  const auto o = FreeRoll(Which::kBullet, 5.0);
  EXPECT_FALSE(o.result.summary.stopped);
  for (const auto& row : QuarterRows(o.result.trace)) {
    EXPECT_LT(std::abs(row.v_mps - 20.0), 1e-6);
    EXPECT_LT(std::abs(row.slip), 1e-6);
  }
}

TEST(BulletPlant, ChangesMomentumByExactlyTheTireImpulse) {
  const auto o = Brake(Which::kBullet, MakeConstantBrake({1000.0}));
  const auto& l = o.result.ledger;
  EXPECT_NEAR(o.start.momentum_nsx - l.momentum_nsx, l.tire_impulse_ns, 1e-9 * l.tire_impulse_ns);
  // The whole mass is carried: m·Δv with m = vehicle.mass_kg.
  EXPECT_NEAR(o.start.momentum_nsx, 342.0 * 20.0, 1e-9);
}

double EnergyResidual(double h) {
  const auto o = Brake(Which::kBullet, MakeConstantBrake({1000.0}), {}, PresetRoad(), h);
  const auto& l = o.result.ledger;
  return (o.start.mechanical_energy_j - l.mechanical_energy_j) - l.brake_work_j - l.slip_work_j;
}

TEST(BulletPlant, ClosesTheEnergyLedgerWithFirstOrderErrorInTheStep) {
  // Kinetic + potential energy lost = brake work + tire slip work, up to the O(h) error of
  // Bullet's semi-implicit Euler. Measured: 5.77 J, 2.90 J, 1.45 J of 69.55 kJ.
  const double e1 = EnergyResidual(2e-4), e2 = EnergyResidual(1e-4), e3 = EnergyResidual(5e-5);
  EXPECT_LT(std::abs(e2), 1e-4 * 69550.0);
  const double order12 = std::log2(std::abs(e1 / e2)), order23 = std::log2(std::abs(e2 / e3));
  EXPECT_NEAR(order12, 1.0, 0.1);
  EXPECT_NEAR(order23, 1.0, 0.1);
}

TEST(BulletPlant, CarriesTheWholeWeightOnTheContactOnAFlatRoad) {
  const auto o = Brake(Which::kBullet, MakeConstantBrake({1000.0}));
  double sum = 0.0;
  size_t n = 0;
  const std::vector<TraceRow> rows = QuarterRows(o.result.trace);
  for (size_t i = 1; i < rows.size(); ++i) {  // row 0 precedes the first solve
    sum += rows[i].fz_n;
    ++n;
  }
  const double mean = sum / static_cast<double>(n);
  EXPECT_NEAR(mean, 342.0 * 9.8, 1e-3 * 342.0 * 9.8);
}

TEST(BulletPlant, GivesABitIdenticalTraceWhenTheSameSceneRunsTwice) {
  const auto a = Brake(Which::kBullet, MakeConstantBrake({1000.0}));
  const auto b = Brake(Which::kBullet, MakeConstantBrake({1000.0}));
  EXPECT_EQ(HashTrace(a.result.trace), HashTrace(b.result.trace));
  EXPECT_EQ(a.result.trace.rows(), b.result.trace.rows());
}

TEST(BulletPlant, NeverSpinsTheWheelBackwardsUnderFullBrake) {
  const auto o = Brake(Which::kBullet, MakeLockBrake({3000.0}));
  for (const auto& row : QuarterRows(o.result.trace)) EXPECT_GE(row.omega_radps, -1e-9);
}

// Stopping distance with `iterations` sequential-impulse iterations per substep.
double DistanceWithIterations(std::unique_ptr<BrakeController> controller, int iterations) {
  const Road road = PresetRoad();
  BulletWorldDef w;
  w.solver_iterations = iterations;
  BulletPlant plant(QuarterCarDef{}, road, w);
  ControlLoop loop(std::move(controller), ControlLoopDef{});
  return RunBraking(plant, loop, road, RunDef{}).summary.stopping_distance_m;
}

TEST(BulletPlant, HasConvergedInSolverIterationsAtTheDefault) {
  // The default (4) must agree with a 50-iteration solve; measured 1e-8 (constant torque) and
  // 1.6e-5 (locked wheel, the hinge motor then holds the wheel against the tire) relative.
  const int kDefault = BulletWorldDef{}.solver_iterations;
  EXPECT_NEAR(DistanceWithIterations(MakeConstantBrake({1000.0}), kDefault),
              DistanceWithIterations(MakeConstantBrake({1000.0}), 50), 1e-6 * 22.97);
  EXPECT_NEAR(DistanceWithIterations(MakeLockBrake({3000.0}), kDefault),
              DistanceWithIterations(MakeLockBrake({3000.0}), 50), 1e-4 * 26.7);
}

}  // namespace
}  // namespace brakelab
