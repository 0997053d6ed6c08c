// The plug-in API: attaching to a user's world, substepping, and guarding the tire callback.
#include "brakelab/plugin/bullet_quarter_car.h"

#include <gtest/gtest.h>

#include "brakelab/tests/support/braking_fixture.h"
#include "brakelab/tests/support/nan_tire.h"
#include "brakelab/tests/support/user_world.h"

namespace brakelab {
namespace {

using testing::UserWorld;

TEST(BulletQuarterCar, GivesTheSameMotionWhetherTheWorldTakesOneOrManySubstepsPerCall) {
  const double h = 1e-4;
  UserWorld one, many;
  auto a = BulletQuarterCar::Attach(one.world, {}, testing::PresetRoad());
  auto b = BulletQuarterCar::Attach(many.world, {}, testing::PresetRoad());
  a->SetBrakeTorque(1000.0);
  b->SetBrakeTorque(1000.0);
  for (int i = 0; i < 1000; ++i) one.world.stepSimulation(h, 1, h);
  for (int i = 0; i < 10; ++i) many.world.stepSimulation(100 * h, 100, h);
  EXPECT_EQ(a->State().v_mps, b->State().v_mps);
  EXPECT_EQ(a->State().omega_radps, b->State().omega_radps);
  EXPECT_EQ(a->State().x_m, b->State().x_m);
}

TEST(BulletQuarterCar, RunsAnAttachedControlLoopAtItsOwnPeriod) {
  const double h = 1e-4;
  UserWorld w;
  auto car = BulletQuarterCar::Attach(w.world, {}, testing::PresetRoad());
  ControlLoopDef def;
  def.physics_step_s = h;
  def.control_period_s = 1e-3;
  car->SetControlLoop(std::make_unique<ControlLoop>(MakeRampBrake({1000.0, 1e4}), def));
  w.world.stepSimulation(0.05, 1000, h);
  // Ramp commands 1e4·t, sampled every 1 ms: at t ≈ 0.05 s the held command is ≈ 490-500 N·m.
  EXPECT_NEAR(car->State().brake_torque_nm, 495.0, 6.0);
  EXPECT_LT(car->State().v_mps, 20.0);
}

TEST(BulletQuarterCar, RemovesEverythingItAddedWhenDestroyed) {
  UserWorld w;
  const int bodies = w.world.getNumCollisionObjects();
  {
    auto car = BulletQuarterCar::Attach(w.world, {}, testing::PresetRoad());
    EXPECT_EQ(w.world.getNumCollisionObjects(), bodies + 2);
    EXPECT_EQ(w.world.getNumConstraints(), 1);
  }
  EXPECT_EQ(w.world.getNumCollisionObjects(), bodies);
  EXPECT_EQ(w.world.getNumConstraints(), 0);
}

TEST(BulletPlant, FailsWithAClearMessageWhenTheTireForceIsNotFinite) {
  BulletPlant plant({}, Road::Uniform(std::make_shared<testing::NanTire>()));
  try {
    for (int i = 0; i < 3; ++i) plant.Advance(100.0);
    FAIL() << "expected a fault";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace brakelab
