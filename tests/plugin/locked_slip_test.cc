// Tire relaxation below the speed floor (tire/relaxation.h TireSlipRatio; docs/design.md
// §9): a sliding wheel reads slip 1 at every speed down to the stop, on both vehicles and both
// plants, and the low-speed end of a rolling stop is stable.
#include <gtest/gtest.h>

#include <cmath>

#include "brakelab/common/config_error.h"
#include "brakelab/plugin/bullet_car_plant.h"
#include "brakelab/tests/support/braking_fixture.h"
#include "brakelab/vehicle/double_track_plant.h"

namespace brakelab {
namespace {

using testing::Brake;
using testing::PresetRoad;
using testing::Which;

constexpr double kStopMps = 0.05;  // well below the 1 m/s floor
// The floored kinematic slip read v/v_floor there (0.05 at the stop). Bullet's hinge motor holds
// a locked wheel to a residual |ω| R of ~2e-8 m/s (measured), hence not 1e-12.
constexpr double kSlipTol = 1e-6;

// Every trace row of a locked quarter-car stop, from 0.5 s (long locked) to the stop.
void ExpectLockedSlipOfOneToTheStop(Which which) {
  RunDef run;
  run.stop_speed_mps = kStopMps;
  const auto o = Brake(which, MakeLockBrake({3000.0}), {}, PresetRoad(), 1e-4, run);
  ASSERT_TRUE(o.result.summary.stopped);
  int below_floor = 0;
  for (const TraceRow& row : QuarterRows(o.result.trace)) {
    if (row.t_s < 0.5) continue;
    EXPECT_NEAR(row.slip, 1.0, kSlipTol) << "t = " << row.t_s << " s, v = " << row.v_mps;
    if (row.v_mps < kDefaultSlipSpeedFloorMps) ++below_floor;
  }
  EXPECT_GT(below_floor, 50);  // the rows below the floor were seen
}

TEST(TireRelaxation, LockedQuarterCarReadsSlipOneDownToTheStopOnTheAnalyticPlant) {
  ExpectLockedSlipOfOneToTheStop(Which::kAnalytic);
}

TEST(TireRelaxation, LockedQuarterCarReadsSlipOneDownToTheStopOnTheBulletPlant) {
  ExpectLockedSlipOfOneToTheStop(Which::kBullet);
}

// The locked car, every wheel, stepped to kStopMps.
void ExpectLockedCarSlipOfOne(CarPlant& plant) {
  const std::array<double, kCarWheels> locked{4000.0, 4000.0, 4000.0, 4000.0};
  int below_floor = 0;
  while (plant.State().speed_mps > kStopMps && plant.State().t_s < 10.0) {
    plant.Advance(locked, 0.0);
    const CarState s = plant.State();
    if (s.t_s < 0.5) continue;
    for (const CarWheelState& w : s.wheels) {
      ASSERT_NEAR(w.slip, 1.0, kSlipTol) << "t = " << s.t_s << " s, v = " << s.speed_mps;
    }
    if (s.speed_mps < kDefaultSlipSpeedFloorMps) ++below_floor;
  }
  EXPECT_LE(plant.State().speed_mps, kStopMps);
  EXPECT_GT(below_floor, 10);
}

TEST(TireRelaxation, LockedCarReadsSlipOneOnEveryWheelDownToTheStopOnTheDoubleTrackPlant) {
  SubsteppedCarPlant plant(std::make_unique<DoubleTrackPlant>(CarDef{}, PresetRoad(), 1e-4), 10);
  ExpectLockedCarSlipOfOne(plant);
}

TEST(TireRelaxation, LockedCarReadsSlipOneOnEveryWheelDownToTheStopOnTheBulletCar) {
  BulletCarPlant plant(CarDef{}, PresetRoad());
  ExpectLockedCarSlipOfOne(plant);
}

TEST(TireRelaxation, KeepsTheKinematicSlipExactlyAtAndAboveTheFloor) {
  // The state has no weight there, whatever it holds.
  for (double state : {-3.0, 0.0, 0.4, 1.0}) {
    EXPECT_EQ(TireSlipRatio(20.0, 18.0, state, 1.0), BrakingSlip(20.0, 18.0 / 0.33, 0.33, 1.0));
    EXPECT_EQ(TireSlipRatio(1.0, 0.7, state, 1.0), (1.0 - 0.7) / 1.0);
    EXPECT_EQ(TireSlipAngle(5.0, 0.5, state, 1.0), std::atan2(0.5, 5.0));
  }
}

TEST(TireRelaxation, EqualsTheKinematicSlipBelowTheFloorOnceRelaxed) {
  // Steady state κ' = (v − ωR)/|v|: the blend reads (v − ωR)/|v|, not the floored value.
  const double v = 0.3, rolling = 0.2;
  EXPECT_NEAR(TireSlipRatio(v, rolling, (v - rolling) / v, 1.0), (v - rolling) / v, 1e-15);
  EXPECT_NEAR(TireSlipAngle(0.3, 0.1, 0.1 / 0.3, 1.0), std::atan2(0.1, 0.3), 1e-15);
}

TEST(TireRelaxation, StopsAConstantTorqueQuarterCarSmoothlyBelowTheFloor) {
  // 1000 N·m (no lock) to 0.05 m/s: the speed falls monotonically and the slip stays in [0, 1]
  // on both plants (no low-speed oscillation or blow-up), and they agree.
  RunDef run;
  run.stop_speed_mps = kStopMps;
  double stop[2];
  for (Which which : {Which::kAnalytic, Which::kBullet}) {
    const auto o = Brake(which, MakeConstantBrake({1000.0}), {}, PresetRoad(), 1e-4, run);
    ASSERT_TRUE(o.result.summary.stopped);
    const std::vector<TraceRow> rows = QuarterRows(o.result.trace);
    for (size_t i = 1; i < rows.size(); ++i) {
      const TraceRow& row = rows[i];
      EXPECT_LE(row.v_mps, rows[i - 1].v_mps) << "t = " << row.t_s;
      EXPECT_GE(row.slip, -1e-9);
      EXPECT_LE(row.slip, 1.0 + 1e-9);
    }
    stop[which == Which::kBullet] = o.result.summary.stopping_distance_m;
  }
  EXPECT_NEAR(stop[1], stop[0], 1e-4 * stop[0]);
}

TEST(TireRelaxation, RefusesANonPositiveRelaxationLengthNamingTheSceneKey) {
  QuarterCarDef quarter;
  quarter.relaxation.longitudinal_m = 0.0;
  try {
    ValidateQuarterCarDef(quarter);
    ADD_FAILURE() << "accepted a zero relaxation length";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "tire.relaxation_longitudinal_m");
  }
  CarDef car;
  car.relaxation.lateral_m = -0.1;
  try {
    ValidateCarDef(car);
    ADD_FAILURE() << "accepted a negative relaxation length";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "tire.relaxation_lateral_m");
  }
}

}  // namespace
}  // namespace brakelab
