// The brakelab Bullet plug-in's quarter vehicle: a chassis body plus one BulletWheel (the braked
// wheel, its hinge and its tire), attached to a user's btDiscreteDynamicsWorld. The wheel applies
// Burckhardt/tabulated tire forces at the contact patch every internal substep. See
// plugin/README.md for the equations, the tick order and the choices.
//
//   chassis (mass m − m_w, no rotation, moves in x–z)
//      │  btHingeConstraint about y at the wheel centre; its angular motor (target 0 rad/s,
//      │  max impulse Tb·h) is the friction brake: it opposes spin, holds ω = 0, never reverses.
//   wheel (mass m_w, spin inertia J, sphere of radius R) on frictionless ground:
//      Bullet's contact solver gives the normal load Fz; the tire force Fx = Fz μ(λ) is ours.
#ifndef BRAKELAB_PLUGIN_BULLET_QUARTER_CAR_H_
#define BRAKELAB_PLUGIN_BULLET_QUARTER_CAR_H_

#include <btBulletDynamicsCommon.h>

#include <memory>
#include <string>

#include "brakelab/controller/control_loop.h"
#include "brakelab/controller/slip_reference.h"
#include "brakelab/plugin/bullet_wheel.h"
#include "brakelab/tire/road.h"
#include "brakelab/vehicle/plant.h"
#include "brakelab/vehicle/quarter_car_def.h"

namespace brakelab {

struct BulletQuarterCarPlacement {
  double start_x_m =
      0.0;  // world x of the wheel centre at t = 0; road distance is measured from it
  double ground_z_m = 0.0;        // world z of the (flat) ground surface the wheel starts on
  double chassis_height_m = 0.5;  // chassis centre of mass above the wheel centre
  // sim.wheel_substeps: the wheel's spin / tire / brake loop in this many parts of each Bullet
  // substep (WheelDef::substeps; plugin/README.md, "Wheel substeps").
  int wheel_substeps = 1;
};

class BulletQuarterCar {
 public:
  // Creates the chassis and its wheel (a BulletWheel), adds them to `world`, and sets the wheel
  // rolling freely at vehicle.initial_speed_mps. The world's gravity must point along −z.
  // The world must outlive the returned object, which removes everything it added on destruction.
  // Validates `def` (throws ConfigError).
  static std::unique_ptr<BulletQuarterCar> Attach(btDiscreteDynamicsWorld& world,
                                                  const QuarterCarDef& def, Road road,
                                                  const BulletQuarterCarPlacement& place = {});
  ~BulletQuarterCar();
  BulletQuarterCar(const BulletQuarterCar&) = delete;
  BulletQuarterCar& operator=(const BulletQuarterCar&) = delete;

  // Brake torque capacity [N·m] for the following substeps (≥ 0).
  void SetBrakeTorque(double torque_nm) { wheel_->SetBrakeTorque(torque_nm); }

  // BulletWheel::PlanFirstStep: a brake torque set before the first stepSimulation then acts in
  // its first substep (of step_s).
  void PlanFirstStep(double step_s) { wheel_->PlanFirstStep(step_s); }
  // BulletWheel::DeferPlans and PlanPending: the owner of the step loop plans each step once.
  void DeferPlans() { wheel_->DeferPlans(); }
  void PlanPending() { wheel_->PlanPending(); }

  // Optional: run `loop` inside every wheel substep (BulletWheel::SetControlLoop).
  void SetControlLoop(std::unique_ptr<ControlLoop> loop, const SlipReferenceDef& reference = {}) {
    wheel_->SetControlLoop(std::move(loop), reference);
  }

  PlantState State() const;
  PlantLedger Ledger() const;

  // Non-empty after the tire callback met a non-finite value; forces are then no longer applied.
  const std::string& fault() const { return wheel_->fault(); }

  const btRigidBody& chassis() const { return *chassis_; }
  const btRigidBody& wheel() const { return wheel_->body(); }
  const BulletWheel& wheel_unit() const { return *wheel_; }
  const QuarterCarDef& def() const { return def_; }
  const Road& road() const { return wheel_->road(); }

 private:
  BulletQuarterCar(btDiscreteDynamicsWorld& world, const QuarterCarDef& def, Road road,
                   const BulletQuarterCarPlacement& place);

  btDiscreteDynamicsWorld& world_;
  QuarterCarDef def_;
  std::unique_ptr<btCollisionShape> chassis_shape_;
  std::unique_ptr<btRigidBody> chassis_;
  std::unique_ptr<BulletWheel> wheel_;  // after chassis_: destroyed first, it hinges to it
};

}  // namespace brakelab

#endif  // BRAKELAB_PLUGIN_BULLET_QUARTER_CAR_H_
