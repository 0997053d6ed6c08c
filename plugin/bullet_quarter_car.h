// The brakelab Bullet plug-in: a quarter vehicle (chassis + spinning wheel) that attaches to a
// user's btDiscreteDynamicsWorld and applies Burckhardt/tabulated tire forces at the contact patch
// every internal substep. See plugin/README.md for the equations, the tick order and the choices.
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

#include "controller/control_loop.h"
#include "controller/slip_reference.h"
#include "plugin/core/plant.h"
#include "plugin/core/quarter_car_def.h"
#include "plugin/tire/road.h"

namespace brakelab {

struct BulletQuarterCarPlacement {
  double start_x_m =
      0.0;  // world x of the wheel centre at t = 0; road distance is measured from it
  double ground_z_m = 0.0;        // world z of the (flat) ground surface the wheel starts on
  double chassis_height_m = 0.5;  // chassis centre of mass above the wheel centre
};

class BulletQuarterCar final : public btActionInterface {
 public:
  // Creates the bodies and the hinge, adds them and this action to `world`, and sets the wheel
  // rolling freely at vehicle.initial_speed_mps. The world's gravity must point along −z.
  // The world must outlive the returned object, which removes everything it added on destruction.
  // Validates `def` (throws ConfigError).
  static std::unique_ptr<BulletQuarterCar> Attach(btDiscreteDynamicsWorld& world,
                                                  const QuarterCarDef& def, Road road,
                                                  const BulletQuarterCarPlacement& place = {});
  ~BulletQuarterCar() override;
  BulletQuarterCar(const BulletQuarterCar&) = delete;
  BulletQuarterCar& operator=(const BulletQuarterCar&) = delete;

  // Brake torque capacity [N·m] for the following substeps (≥ 0).
  void SetBrakeTorque(double torque_nm);

  // Optional: run `loop` inside every substep (zero-order hold at its control period), so the ABS
  // runs at its own rate however the caller steps the world. Pass nullptr to go back to
  // SetBrakeTorque. The loop's physics_step_s must equal the world's fixed substep.
  // The slip reference λd(t) given to the controller (default: the paper's step to 0.1).
  void SetControlLoop(std::unique_ptr<ControlLoop> loop, const SlipReferenceDef& reference = {});

  PlantState State() const;
  PlantLedger Ledger() const;

  // Non-empty after the tire callback met a non-finite value; forces are then no longer applied.
  const std::string& fault() const { return fault_; }

  const btRigidBody& chassis() const { return *chassis_; }
  const btRigidBody& wheel() const { return *wheel_; }
  const QuarterCarDef& def() const { return def_; }
  const Road& road() const { return road_; }

  // btActionInterface: called by Bullet once per internal substep, after integrateTransforms.
  void updateAction(btCollisionWorld* world, btScalar step_s) override;
  void debugDraw(btIDebugDraw*) override {}

 private:
  BulletQuarterCar(btDiscreteDynamicsWorld& world, const QuarterCarDef& def, Road road,
                   const BulletQuarterCarPlacement& place);
  double NormalLoadFromContacts(btScalar step_s) const;

  btDiscreteDynamicsWorld& world_;
  QuarterCarDef def_;
  Road road_;
  BulletQuarterCarPlacement place_;

  std::unique_ptr<btCollisionShape> chassis_shape_;
  std::unique_ptr<btCollisionShape> wheel_shape_;
  std::unique_ptr<btRigidBody> chassis_;
  std::unique_ptr<btRigidBody> wheel_;
  std::unique_ptr<btHingeConstraint> hinge_;
  btJointFeedback feedback_{};
  std::unique_ptr<ControlLoop> loop_;
  SlipReferenceDef reference_;

  // The state Bullet solved in the last substep, captured before the tire impulse for the next
  // substep changes the velocities: every constraint holds in it, so it is what sensors read.
  struct Solved {
    double x_m = 0.0, v_mps = 0.0, v_hub_mps = 0.0, omega_radps = 0.0;
  };
  Solved Capture() const;

  double brake_torque_nm_ = 0.0;
  double time_s_ = 0.0;
  Solved solved_;
  // Last tire evaluation (the force applied for the coming substep).
  double last_mu_ = 0.0, last_fx_n_ = 0.0, last_fz_n_ = 0.0;
  PlantLedger ledger_;
  std::string fault_;
};

}  // namespace brakelab

#endif  // BRAKELAB_PLUGIN_BULLET_QUARTER_CAR_H_
