// BulletPlant: a self-contained Bullet world (flat frictionless ground, gravity −z) holding one
// BulletQuarterCar, stepped one fixed substep per Advance (the wheel's loop in wheel_substeps
// parts of it). This is the default plant of
// `brakelab run`. To use the quarter car in your own world, see BulletQuarterCar::Attach.
#ifndef BRAKELAB_PLUGIN_BULLET_PLANT_H_
#define BRAKELAB_PLUGIN_BULLET_PLANT_H_

#include <memory>

#include "brakelab/tire/road.h"
#include "brakelab/vehicle/plant.h"
#include "brakelab/vehicle/quarter_car_def.h"

namespace brakelab {

class BulletQuarterCar;

struct BulletWorldDef {
  double physics_step_s = 1e-4;  // sim.physics_step_s: Bullet's fixed substep h
  // sim.solver_iterations: sequential-impulse iterations per substep. 4 is converged here: the
  // stopping distance moves < 2e-5 relative against 50 (tests/plugin/bullet_invariants_test.cc),
  // and the step costs 30 % fewer instructions than Bullet's default of 10 (bench/README.md).
  int solver_iterations = 4;
  // sim.wheel_substeps: the wheel's spin / tire / brake loop in this many parts of each substep
  // (plugin/README.md, "Wheel substeps"). 1 (the default) steps everything at physics_step_s;
  // scenes/paper_dry_asphalt_constant.toml runs Bullet at 1e-3 s with 10.
  int wheel_substeps = 1;
};

void ValidateBulletWorldDef(const BulletWorldDef& def);  // throws ConfigError

class BulletPlant final : public Plant {
 public:
  BulletPlant(const QuarterCarDef& def, Road road, const BulletWorldDef& world = {});
  ~BulletPlant() override;

  // Sets the brake torque and takes exactly one fixed substep (checked: stepSimulation must
  // report one substep). Throws std::runtime_error if the tire callback reported a fault.
  void Advance(double brake_torque_nm) override;
  PlantState State() const override;
  PlantLedger Ledger() const override;
  double step_s() const override;
  std::string Name() const override { return "bullet"; }

  const BulletQuarterCar& car() const;

 private:
  struct World;  // Bullet objects; keeps btBulletDynamicsCommon.h out of this header
  std::unique_ptr<World> world_;
};

}  // namespace brakelab

#endif  // BRAKELAB_PLUGIN_BULLET_PLANT_H_
