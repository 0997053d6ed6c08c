#include "brakelab/plugin/bullet_plant.h"

#include <btBulletDynamicsCommon.h>

#include <stdexcept>
#include <string>

#include "brakelab/common/config_error.h"
#include "brakelab/plugin/bullet_quarter_car.h"
#include "brakelab/plugin/bullet_world.h"

namespace brakelab {

void ValidateBulletWorldDef(const BulletWorldDef& def) {
  RequirePositive(def.physics_step_s, "sim.physics_step_s");
  if (def.physics_step_s > 0.01)
    throw ConfigError("sim.physics_step_s", "a step of at most 0.01 s");
  if (def.solver_iterations < 1 || def.solver_iterations > 1000) {
    throw ConfigError("sim.solver_iterations", "an integer in [1, 1000]");
  }
  if (def.wheel_substeps < 1 || def.wheel_substeps > 1000) {
    throw ConfigError("sim.wheel_substeps", "an integer in [1, 1000]");
  }
}

// The car is declared after the world, so it leaves the world before the world goes.
struct BulletPlant::World {
  World(const BulletWorldDef& d, double gravity_mps2)
      : def(d), bullet(gravity_mps2, d.solver_iterations) {}
  BulletWorldDef def;
  BulletWorld bullet;
  btStaticPlaneShape ground_shape{btVector3(0.0, 0.0, 1.0), 0.0};
  std::unique_ptr<btRigidBody> ground;
  std::unique_ptr<BulletQuarterCar> car;
};

BulletPlant::BulletPlant(const QuarterCarDef& def, Road road, const BulletWorldDef& wdef) {
  ValidateBulletWorldDef(wdef);
  world_ = std::make_unique<World>(wdef, def.gravity_mps2);
  World& w = *world_;
  btRigidBody::btRigidBodyConstructionInfo gci(0.0, nullptr, &w.ground_shape);
  w.ground = std::make_unique<btRigidBody>(gci);
  w.ground->setFriction(0.0);
  w.ground->setRollingFriction(0.0);
  w.ground->setRestitution(0.0);
  w.bullet.world.addRigidBody(w.ground.get());
  BulletQuarterCarPlacement place;
  place.wheel_substeps = wdef.wheel_substeps;
  w.car = BulletQuarterCar::Attach(w.bullet.world, def, std::move(road), place);
  // The brake of each Advance then acts over that same step, as in the analytic plant; Advance
  // plans each step once its torque is set.
  w.car->DeferPlans();
  w.car->PlanFirstStep(wdef.physics_step_s);
}

BulletPlant::~BulletPlant() = default;

void BulletPlant::Advance(double brake_torque_nm) {
  World& w = *world_;
  w.car->SetBrakeTorque(brake_torque_nm);
  w.car->PlanPending();
  w.bullet.StepOnce(w.def.physics_step_s);
  if (!w.car->fault().empty()) throw std::runtime_error("bullet plant: " + w.car->fault());
}

PlantState BulletPlant::State() const { return world_->car->State(); }
PlantLedger BulletPlant::Ledger() const { return world_->car->Ledger(); }
double BulletPlant::step_s() const { return world_->def.physics_step_s; }
const BulletQuarterCar& BulletPlant::car() const { return *world_->car; }

}  // namespace brakelab
