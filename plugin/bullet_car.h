// The brakelab Bullet plug-in's 4-wheel car (docs/design.md §9): a chassis body and four braked
// wheel bodies, each wheel on a btHinge2Constraint (steer, suspension travel, spin), attached to
// a user's btDiscreteDynamicsWorld. See plugin/README.md, "The car", for the equations, the tick
// order and the choices.
//
//   chassis (sprung mass m − 4 m_w, inertias roll/pitch/yaw of CarDef, collides with nothing)
//      │  btHinge2Constraint per corner: x, y of the hub and camber locked; steer held at δ
//      │  (front) or 0 (rear); suspension travel along the chassis's z free, with brakelab's
//      │  spring k_s and damper c_s; spin free, its motor (target 0, max impulse Tb·h) the brake
//   wheel i (m_w, spin inertia J, a tire-deflection spring k_t against the flat road for Fz)
//      tire force {Fx, Fy} = TireModel::Force(κ, α, Fz) of the surface Road::TireAt(x, y) under
//      the contact point, in the wheel's heading frame, applied there as an impulse.
//
// Frames: world z up (gravity −z); the road's x, y are the world's minus the car's start CG.
// Wheels are indexed as in car_def.h (front-left, front-right, rear-left, rear-right).
#ifndef BRAKELAB_PLUGIN_BULLET_CAR_H_
#define BRAKELAB_PLUGIN_BULLET_CAR_H_

#include <btBulletDynamicsCommon.h>

#include <array>
#include <memory>
#include <string>

#include "brakelab/controller/control_loop.h"
#include "brakelab/controller/slip_reference.h"
#include "brakelab/plugin/bullet_wheel.h"
#include "brakelab/tire/relaxation.h"
#include "brakelab/tire/road.h"
#include "brakelab/vehicle/car_def.h"
#include "brakelab/vehicle/car_state.h"

namespace brakelab {

// What the Bullet car needs beyond the CarDef both plants share. Keys: bullet_car.*.
struct BulletCarOptions {
  double start_x_m = 0.0;   // world x of the whole car's CG at t = 0 (road x = world x − this)
  double start_y_m = 0.0;   // world y of it (road y = world y − this)
  double ground_z_m = 0.0;  // world z of the flat road surface
  // Bullet's implicit gyroscopic solve on every body of the car (off only to show what it does).
  GyroscopicTerm gyroscopic = GyroscopicTerm::kImplicitBody;
  // Wheel substeps per Bullet substep H: the stiff wheel-spin / tire / brake loop (and the ABS
  // loops) run at H / wheel_substeps inside each world step; 1 = everything at H.
  int wheel_substeps = 1;
};

void ValidateBulletCarOptions(const BulletCarOptions& options);  // throws ConfigError

class BulletCar final : public btActionInterface {
 public:
  // Creates the chassis, the four wheels and their joints at static equilibrium (springs and
  // tires pre-loaded to the static corner loads, CG at vehicle.cg_height_m), all moving straight
  // ahead along +x at vehicle.initial_speed_mps with the wheels rolling freely, and adds them
  // and this action to `world` (gravity must point along −z). The world must outlive the
  // returned object, which removes everything it added on destruction. Validates `def` and
  // `options` (throws ConfigError).
  static std::unique_ptr<BulletCar> Attach(btDiscreteDynamicsWorld& world, const CarDef& def,
                                           Road road, const BulletCarOptions& options = {});
  ~BulletCar() override;
  BulletCar(const BulletCar&) = delete;
  BulletCar& operator=(const BulletCar&) = delete;

  // Road-wheel angle δ [rad] of both front wheels (> 0 turns left; no Ackermann: both the same
  // angle). The joints' steer rows take it from the next substep on, correcting 80 % of the
  // remaining error per substep. Non-finite means 0.
  void SetSteering(double steer_rad);

  // Brake torque capacity [N·m] of one wheel (CarWheel index) for the following substeps
  // (≥ 0; non-finite means 0). Between two steps it re-plans that wheel's coming substep (its
  // spin loop, tire and brake impulses), so that the torque acts from the next solve, as in the
  // analytic plant; from the second step on (the first, before any updateAction, has no plan:
  // the car is attached rolling free). Throws std::out_of_range for a bad index.
  void SetBrakeTorque(int wheel, double torque_nm);

  // Drive torque [N·m, > 0 spins the wheel forward] of one wheel for the following substeps, its
  // reaction on the chassis about the wheel's axle (non-finite means 0); re-planned like the
  // brake's. Throws std::out_of_range for a bad index.
  void SetDriveTorque(int wheel, double torque_nm);

  // For the owner of the step loop (BulletCarPlant): from now on updateAction leaves each
  // wheel's plan for the coming substep to PlanWheels, which the owner calls once it has set
  // that step's torques, so that each step's wheel substeps run once (a re-plan runs them
  // twice). The physics is the re-plan's. A step taken without PlanWheels is a fault.
  void DeferWheelPlans();
  // Plans every wheel's coming substep, once per step, after DeferWheelPlans (else a no-op).
  void PlanWheels();

  // Optional: run `loop` inside every wheel substep of that wheel (zero-order hold at its
  // control period), measuring that wheel's ω and hub speed along its heading. Its
  // physics_step_s must equal the wheel substep (world substep / wheel_substeps). Pass nullptr
  // to go back to SetBrakeTorque.
  void SetControlLoop(int wheel, std::unique_ptr<ControlLoop> loop,
                      const SlipReferenceDef& reference = {});

  CarState State() const;
  CarLedger Ledger() const;

  // Non-empty after the tire callback met a non-finite value; forces are then no longer applied.
  const std::string& fault() const { return fault_; }

  // The car's angular momentum about its centre of mass now [N·m·s, world frame], and the sum of
  // the angular impulses of the tire forces about the centre of mass at their instants: the
  // only external moments on the car, so the first changes by the second (tested).
  btVector3 AngularMomentumAboutCg() const;
  const btVector3& tire_angular_impulse_nms() const { return tire_angular_impulse_; }

  const btRigidBody& chassis() const { return *chassis_; }
  const btRigidBody& wheel(int i) const { return *corner(i).body; }
  const CarDef& def() const { return def_; }
  const CarMassProperties& mass_properties() const { return props_; }
  const BulletCarOptions& options() const { return options_; }
  const Road& road() const { return road_; }

  // btActionInterface: called by Bullet once per internal substep, after integrateTransforms.
  void updateAction(btCollisionWorld* world, btScalar step_s) override;
  void debugDraw(btIDebugDraw*) override {}

 private:
  BulletCar(btDiscreteDynamicsWorld& world, const CarDef& def, Road road,
            const BulletCarOptions& options);

  // One wheel's state as Bullet solved it in the last substep (before this substep's impulses).
  struct Solved {
    btVector3 hub, v_hub;               // wheel centre position and velocity [world]
    btVector3 forward, left;            // heading frame on the ground plane [world]
    double omega_radps = 0.0;           // spin relative to the chassis about the axle
    double vx_mps = 0.0, vy_mps = 0.0;  // hub velocity along forward / left
    double travel_m = 0.0;              // suspension: hub above its rest point along chassis z
    double travel_rate_mps = 0.0;       // its rate
    double loaded_radius_m = 0.0;       // hub above the road
    // The tire's slips at this state (what the coming substep's plan starts from): State()'s.
    double slip = 0.0, slip_angle_rad = 0.0;
  };
  // What the tire and brake did over the coming substep (means over the wheel substeps).
  struct Applied {
    double fx_n = 0.0, fy_n = 0.0, fz_n = 0.0;
    double brake_torque_nm = 0.0;
    double optimal_slip = 0.0, mu_max = 0.0;
    // The rolling resistance's angular impulse over the world substep, signed like ω (it acts
    // on the wheel alone: its reaction is at the road, docs/design.md §9).
    double rolling_resistance_nms = 0.0;
  };
  // What one wheel's plan for the coming substep applied, so that a torque set between two steps
  // can take it back and plan again (SetBrakeTorque).
  struct Plan {
    bool valid = false;
    double step_s = 0.0;
    SlipRelaxation relax;  // before the plan's wheel substeps
    Applied applied;       // before them
    double brake_work_j = 0.0;
    btVector3 tire_impulse{0.0, 0.0, 0.0};  // on the wheel, at its centre [world]
    btVector3 wheel_torque_impulse{0.0, 0.0, 0.0}, chassis_torque_impulse{0.0, 0.0, 0.0};
    btVector3 tire_angular_impulse{0.0, 0.0, 0.0};  // about the car's CG
  };
  struct Corner {
    btVector3 mount_in_chassis;  // hub at rest, chassis body frame
    double free_radius_m = 0.0;  // tire radius at zero load: R + static Fz / k_t
    double preload_n = 0.0;      // spring force at rest: static Fz − m_w g
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btRigidBody> body;
    std::unique_ptr<btHinge2Constraint> joint;
    std::unique_ptr<ControlLoop> loop;
    SlipReferenceDef reference;
    double brake_torque_nm = 0.0;
    double drive_torque_nm = 0.0;
    SlipRelaxation relax;  // κ', z (relaxation.h), tracked every wheel substep
    Solved solved;
    Applied applied;
    Plan plan;
  };

  const Corner& corner(int i) const;
  Corner& corner(int i);
  Solved Capture(const Corner& c) const;
  void CaptureChassis();
  // Runs one wheel's spin / tire / brake loop over the world substep `step_s` in
  // wheel_substeps parts; fills c.applied and returns the tire impulse [world] and the brake
  // impulse capacity for Bullet's motor. Returns false (and sets fault_) on a non-finite value.
  bool WheelSubsteps(int i, double step_s, btVector3& tire_impulse, double& motor_impulse);
  // Plans wheel i's coming substep of `step_s` and applies its impulses (tire, spin, drive,
  // rolling resistance; the brake as the joint's motor limit), recording them in its Plan.
  // Returns false on a fault.
  bool PlanWheel(int i, double step_s);
  // Takes back what wheel i's plan applied.
  void UnplanWheel(int i);
  // A torque changed between two steps: plans wheel i's coming substep again.
  void Replan(int i);

  btDiscreteDynamicsWorld& world_;
  CarDef def_;
  CarMassProperties props_;
  Road road_;
  BulletCarOptions options_;

  std::unique_ptr<btCollisionShape> chassis_shape_;
  std::unique_ptr<btRigidBody> chassis_;
  std::array<Corner, kCarWheels> corners_;  // after chassis_: destroyed first

  double steer_rad_ = 0.0;
  double time_s_ = 0.0;
  bool started_ = false;         // the first substep has run
  bool deferred_ = false;        // DeferWheelPlans
  double pending_step_s_ = 0.0;  // deferred: the substep whose wheel plans are still to make
  // The chassis as solved in the last substep.
  double yaw_rad_ = 0.0;  // unwrapped
  double pitch_rad_ = 0.0, roll_rad_ = 0.0;
  btVector3 cg_, v_cg_;
  double yaw_rate_radps_ = 0.0;

  btVector3 tire_impulse_{0.0, 0.0, 0.0};
  btVector3 tire_angular_impulse_{0.0, 0.0, 0.0};
  double brake_work_j_ = 0.0;
  std::string fault_;
};

}  // namespace brakelab

#endif  // BRAKELAB_PLUGIN_BULLET_CAR_H_
