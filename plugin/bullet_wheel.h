// One braked wheel of the brakelab Bullet plug-in, hinged to any chassis body of a user's
// btDiscreteDynamicsWorld. It owns the wheel body, the hinge (whose angular motor is the friction
// brake) and the tire: every internal substep it reads the solved state, runs its optional ABS
// loop, and applies the tire force Fx = Fz μ(λ) as an impulse at the contact patch. A vehicle is a
// chassis plus any number of these: BulletQuarterCar has one; a 4-wheel car has four
// (docs/design.md §8). See plugin/README.md for the equations, the tick order and the choices.
//
// Frames: the wheel's forward direction is the chassis's local x, its axle the chassis's local y
// (both in world coordinates through the chassis's current orientation); the world's up is +z
// (gravity along −z). The wheel is a sphere, so its contact point is straight below the hub.
#ifndef BRAKELAB_PLUGIN_BULLET_WHEEL_H_
#define BRAKELAB_PLUGIN_BULLET_WHEEL_H_

#include <btBulletDynamicsCommon.h>

#include <memory>
#include <string>

#include "brakelab/controller/control_loop.h"
#include "brakelab/controller/slip_reference.h"
#include "brakelab/tire/relaxation.h"
#include "brakelab/tire/road.h"
#include "brakelab/vehicle/quarter_car_def.h"

namespace brakelab {

struct WheelDef {
  double mass_kg = 20.0;       // vehicle.wheel_mass_kg
  double inertia_kgm2 = 0.65;  // vehicle.wheel_inertia_kgm2: spin inertia J
  double radius_m = 0.33;      // vehicle.wheel_radius_m: rolling radius R
  double slip_speed_floor_mps = kDefaultSlipSpeedFloorMps;  // tire.slip_speed_floor_mps
  RelaxationDef relaxation;    // tire.relaxation_longitudinal_m: κ' below the floor
  DisturbanceDef disturbance;  // brake-torque ripple of this brake
  // sim.wheel_substeps: the spin / tire / brake loop (and an attached ABS loop) runs in this
  // many equal parts of every Bullet substep (plugin/README.md, "Wheel substeps"); 1 = at it.
  int substeps = 1;
};

// The wheel of a quarter car (its wheel_* keys, slip floor, relaxation and disturbance), its
// loop in `substeps` parts of each Bullet substep.
WheelDef WheelDefOf(const QuarterCarDef& car, int substeps = 1);

void ValidateWheelDef(const WheelDef& def);  // throws ConfigError naming the scene key

// What the wheel's sensors and tire saw in the last substep.
struct WheelState {
  double t_s = 0.0;                // time since Attach
  double x_m = 0.0;                // hub's distance along the road (odometer, see Capture)
  double hub_speed_mps = 0.0;      // hub velocity along the forward direction
  double chassis_speed_mps = 0.0;  // the chassis's centre-of-mass velocity along it, same instant
  double omega_radps = 0.0;        // spin relative to the chassis, about the axle
  double slip = 0.0;  // the tire's braking slip (relaxation.h TireSlipRatio) at this instant
  double mu = 0.0, fx_n = 0.0, fz_n = 0.0;  // the tire force applied for the coming substep
  double brake_torque_nm = 0.0;             // brake capacity commanded for the coming substep
};

// Work and impulse the wheel has exchanged since Attach (for the vehicle's ledgers).
struct WheelLedger {
  double brake_work_j = 0.0;     // ∫ T_applied ω dt (the hinge motor's delivered torque)
  double tire_impulse_ns = 0.0;  // ∫ Fx dt
  double slip_work_j = 0.0;      // ∫ Fx (v_hub − ω R) dt
};

class BulletWheel final : public btActionInterface {
 public:
  // Creates the wheel at `hub_in_chassis` (chassis body frame [m]), hinged to `chassis` about
  // the chassis's y axis, rolling freely with the chassis's current velocity at the hub. Adds the
  // body, the hinge and this action to `world`; both must outlive the returned object, which
  // removes everything it added on destruction. The road's distance 0 is at world x =
  // `road_origin_x_m`. Validates `def` (throws ConfigError).
  static std::unique_ptr<BulletWheel> Attach(btDiscreteDynamicsWorld& world, btRigidBody& chassis,
                                             const btVector3& hub_in_chassis, const WheelDef& def,
                                             Road road, double road_origin_x_m);
  ~BulletWheel() override;
  BulletWheel(const BulletWheel&) = delete;
  BulletWheel& operator=(const BulletWheel&) = delete;

  // Brake torque capacity [N·m] for the following substeps (≥ 0; non-finite means 0). Set
  // between two stepSimulation calls, it acts from the next solve on: the coming substep, which
  // updateAction planned with the old torque, is planned again (its tire impulse taken back).
  void SetBrakeTorque(double torque_nm);

  // Plans the first substep (of step_s, the world's fixed substep) now, so that a brake torque set
  // before the first stepSimulation acts in it, as in the analytic plant; without it the brake
  // starts one substep late. BulletPlant calls it. No normal load is known yet: Fx = 0 in it.
  void PlanFirstStep(double step_s);

  // For the owner of the step loop (BulletPlant): from now on updateAction leaves the coming
  // substep's plan to PlanPending, which the owner calls once it has set that step's torque, so
  // the wheel substeps run once a step (a re-plan on every torque change runs them twice). The
  // physics is the re-plan's.
  void DeferPlans() { deferred_ = true; }
  // Plans the coming substep if updateAction (or PlanFirstStep) left it pending.
  void PlanPending();

  // Optional: run `loop` inside every wheel substep (zero-order hold at its control period), so the
  // ABS runs at its own rate however the caller steps the world. It measures the hub speed and ω.
  // Pass nullptr to go back to SetBrakeTorque. The loop's physics_step_s must equal the wheel
  // substep (the world's fixed substep / WheelDef::substeps). `reference` is the slip reference
  // λd(t) given to the controller.
  void SetControlLoop(std::unique_ptr<ControlLoop> loop, const SlipReferenceDef& reference = {});

  WheelState State() const;
  const WheelLedger& Ledger() const { return ledger_; }

  // Non-empty after the tire callback met a non-finite value; forces are then no longer applied.
  const std::string& fault() const { return fault_; }

  const btRigidBody& body() const { return *wheel_; }
  const WheelDef& def() const { return def_; }
  const Road& road() const { return road_; }

  // btActionInterface: called by Bullet once per internal substep, after integrateTransforms.
  void updateAction(btCollisionWorld* world, btScalar step_s) override;
  void debugDraw(btIDebugDraw*) override {}

 private:
  BulletWheel(btDiscreteDynamicsWorld& world, btRigidBody& chassis, const btVector3& hub_in_chassis,
              const WheelDef& def, Road road, double road_origin_x_m);
  double NormalLoadFromContacts(btScalar step_s) const;

  // The state Bullet solved in the last substep, captured before the tire impulse for the next
  // substep changes the velocities: every constraint holds in it, so it is what sensors read.
  // x_m is the hub's odometer: the trapezoid rule over the solved hub speeds, second order in the
  // step where Bullet's semi-implicit Euler position (x + h v_new) is first order (at a 1e-3 s
  // step it would put the 23 m constant-torque stop 1 cm short, plugin/README.md).
  struct Solved {
    double x_m = 0.0, hub_speed_mps = 0.0, chassis_speed_mps = 0.0, omega_radps = 0.0;
  };
  Solved Capture(const Solved& previous, double step_s) const;
  // Plans the coming substep from plan_ (restoring the states it saved) and applies it.
  void ApplyPlan();
  // The tire's slip, μ and Fx at ω, v and the load Fz, from the relaxation state now.
  struct Instant {
    double slip = 0.0, mu = 0.0, fx_n = 0.0;
  };
  Instant InstantAt(const TireModel& tire, double omega_radps, double v_mps, double fz_n) const;
  // What State() reports: the values at the solved state.
  void Record(const Instant& now, double fz_n);
  // Runs the spin / tire / brake loop over the Bullet substep `step_s` in def_.substeps parts;
  // returns false (and sets fault_) on a non-finite value.
  bool WheelSubsteps(double step_s, double fz_n, double accel_mps2, double& tire_impulse_ns,
                     double& motor_impulse_ns);

  btDiscreteDynamicsWorld& world_;
  btRigidBody& chassis_;
  WheelDef def_;
  Road road_;
  double road_origin_x_m_;

  std::unique_ptr<btCollisionShape> shape_;
  std::unique_ptr<btRigidBody> wheel_;
  std::unique_ptr<btHingeConstraint> hinge_;
  btJointFeedback feedback_{};
  std::unique_ptr<ControlLoop> loop_;
  SlipReferenceDef reference_;

  double brake_torque_nm_ = 0.0;
  double time_s_ = 0.0;
  bool started_ = false;  // a substep has been solved (the hub acceleration is known)
  Solved solved_;
  SlipRelaxation relax_;  // κ' (relaxation.h)
  double last_slip_ = 0.0, last_mu_ = 0.0, last_fx_n_ = 0.0, last_fz_n_ = 0.0;
  // The coming substep's plan: its inputs and the states before it, so SetBrakeTorque can redo it.
  struct Plan {
    bool valid = false;
    double step_s = 0.0, fz_n = 0.0, accel_mps2 = 0.0;
    SlipRelaxation relax;
    WheelLedger ledger;
    double tire_impulse_ns = 0.0;  // applied to the wheel
  };
  Plan plan_;
  bool deferred_ = false;  // DeferPlans
  bool pending_ = false;   // deferred: plan_ holds the coming substep's inputs, not yet applied
  WheelLedger ledger_;
  std::string fault_;
};

// Whether Bullet adds the gyroscopic term ω × Iω of a body's Euler equations.
enum class GyroscopicTerm {
  kOff,           // the quarter car: its wheel spins about a held principal axis, chassis fixed
  kImplicitBody,  // BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY: the 4-wheel car (docs/design.md §9)
};

// Turns a rigid body into one whose only forces are brakelab's and the constraints': no Bullet
// friction, restitution or damping, never deactivated (docs/design.md §4), and the gyroscopic
// term as asked (none by default).
void MakeFrictionlessMover(btRigidBody& body, GyroscopicTerm gyroscopic = GyroscopicTerm::kOff);

}  // namespace brakelab

#endif  // BRAKELAB_PLUGIN_BULLET_WHEEL_H_
