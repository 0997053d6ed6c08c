#include "brakelab/plugin/bullet_car_plant.h"

#include <btBulletDynamicsCommon.h>

#include <stdexcept>
#include <string>

#include "brakelab/common/config_error.h"
#include "brakelab/plugin/bullet_car.h"
#include "brakelab/plugin/bullet_world.h"

namespace brakelab {

void ValidateBulletCarWorldDef(const BulletCarWorldDef& def) {
  RequirePositive(def.physics_step_s, "sim.physics_step_s");
  if (def.physics_step_s > 0.01) {
    throw ConfigError("sim.physics_step_s", "a step of at most 0.01 s");
  }
  if (def.wheel_substeps < 1 || def.wheel_substeps > 1000) {
    throw ConfigError("sim.wheel_substeps", "an integer in [1, 1000]");
  }
  if (def.solver_iterations < 1 || def.solver_iterations > 1000) {
    throw ConfigError("sim.solver_iterations", "an integer in [1, 1000]");
  }
}

// The car has no contacts (its normal loads are tire-deflection springs against the flat road),
// so the world needs no ground body. The car is declared after the world, so it leaves first.
struct BulletCarPlant::World {
  World(const BulletCarWorldDef& d, double gravity_mps2)
      : def(d), bullet(gravity_mps2, d.solver_iterations) {}
  BulletCarWorldDef def;
  BulletWorld bullet;
  std::unique_ptr<BulletCar> car;
};

BulletCarPlant::BulletCarPlant(const CarDef& def, Road road, const BulletCarWorldDef& wdef) {
  ValidateBulletCarWorldDef(wdef);
  world_ = std::make_unique<World>(wdef, def.gravity_mps2);
  BulletCarOptions options;
  options.wheel_substeps = wdef.wheel_substeps;
  world_->car = BulletCar::Attach(world_->bullet.world, def, std::move(road), options);
  world_->car->DeferWheelPlans();  // Advance plans each step once its torques are set
}

BulletCarPlant::~BulletCarPlant() = default;

void BulletCarPlant::Advance(const std::array<double, kCarWheels>& brake_torque_nm,
                             double steer_rad) {
  World& w = *world_;
  for (int i = 0; i < kCarWheels; ++i) w.car->SetBrakeTorque(i, brake_torque_nm[i]);
  w.car->SetSteering(steer_rad);
  w.car->PlanWheels();
  w.bullet.StepOnce(w.def.physics_step_s);
  if (!w.car->fault().empty()) throw std::runtime_error("bullet plant: " + w.car->fault());
}

void BulletCarPlant::SetDriveTorque(const std::array<double, kCarWheels>& drive_torque_nm) {
  for (int i = 0; i < kCarWheels; ++i) world_->car->SetDriveTorque(i, drive_torque_nm[i]);
}

CarState BulletCarPlant::State() const { return world_->car->State(); }
CarLedger BulletCarPlant::Ledger() const { return world_->car->Ledger(); }
double BulletCarPlant::step_s() const { return world_->def.physics_step_s; }
const BulletCar& BulletCarPlant::car() const { return *world_->car; }

}  // namespace brakelab
