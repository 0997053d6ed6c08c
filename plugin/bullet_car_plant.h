// BulletCarPlant: a self-contained Bullet world (gravity −z) holding one BulletCar, stepped one
// fixed world step per Advance; the plant `brakelab run` uses for vehicle.type = "car". To put
// the car in your own world, see BulletCar::Attach.
#ifndef BRAKELAB_PLUGIN_BULLET_CAR_PLANT_H_
#define BRAKELAB_PLUGIN_BULLET_CAR_PLANT_H_

#include <memory>

#include "brakelab/tire/road.h"
#include "brakelab/vehicle/car_def.h"
#include "brakelab/vehicle/car_plant.h"

namespace brakelab {

class BulletCar;

struct BulletCarWorldDef {
  double physics_step_s = 1e-3;  // sim.physics_step_s: Bullet's fixed world step H
  // sim.wheel_substeps: the wheel-spin/tire/brake loop runs at H / wheel_substeps inside each
  // world step (plugin/README.md, "Wheel substeps").
  int wheel_substeps = 10;
  // sim.solver_iterations: 6 for the car (plugin/README.md, "Solver iterations": 4 leaves a
  // yaw drift of 1e-6 rad in symmetric braking at 1e-3 s).
  int solver_iterations = 6;
};

void ValidateBulletCarWorldDef(const BulletCarWorldDef& def);  // throws ConfigError

class BulletCarPlant final : public CarPlant {
 public:
  BulletCarPlant(const CarDef& def, Road road, const BulletCarWorldDef& world = {});
  ~BulletCarPlant() override;

  // Sets every brake and the steering, and takes exactly one world step (checked). Throws
  // std::runtime_error if the tire callback reported a fault.
  void Advance(const std::array<double, kCarWheels>& brake_torque_nm, double steer_rad) override;
  void SetDriveTorque(const std::array<double, kCarWheels>& drive_torque_nm) override;
  CarState State() const override;
  CarLedger Ledger() const override;
  double step_s() const override;
  std::string Name() const override { return "bullet"; }

  const BulletCar& car() const;

 private:
  struct World;  // Bullet objects; keeps btBulletDynamicsCommon.h out of this header
  std::unique_ptr<World> world_;
};

}  // namespace brakelab

#endif  // BRAKELAB_PLUGIN_BULLET_CAR_PLANT_H_
