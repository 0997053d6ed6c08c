// The car's braking run: a CarPlant, one ControlLoop per wheel and the driver's steering, stepped
// together until the CG speed reaches the stop speed, with the trace sampled at the output rate
// and the docs/design.md §6 metrics (per wheel and for the car) computed from every step.
#ifndef BRAKELAB_SIM_CAR_RUN_H_
#define BRAKELAB_SIM_CAR_RUN_H_

#include <array>
#include <memory>

#include "brakelab/controller/axle_strategy.h"
#include "brakelab/controller/control_loop.h"
#include "brakelab/controller/esc.h"
#include "brakelab/sim/run.h"
#include "brakelab/tire/road.h"
#include "brakelab/vehicle/car_def.h"
#include "brakelab/vehicle/car_plant.h"
#include "brakelab/vehicle/driver.h"
#include "brakelab/vehicle/powertrain.h"
#include "brakelab/vehicle/steering.h"

namespace brakelab {

// The car's trace columns: these body columns, then every wheel column once per wheel, prefixed
// fl_, fr_, rl_, rr_ (sim/README.md, "The run"); a hydraulic brake adds each
// wheel's pressure_pa and valve after its columns.
// With ESC on, the ESC's reference yaw rate, sideslip estimate and yaw moment follow.
std::vector<std::string> CarTraceColumns(bool hydraulic = false, bool esc = false);

// The ESC's nominal vehicle (controller/esc.h) from the car: its mass, axle distances, track,
// wheel radius and whole-car yaw inertia, and each axle's cornering stiffness as its static load
// times the slope μ'(0) of the tyre at the start position (the rear's times rear_grip_scale).
EscVehicle EscVehicleOf(const CarDef& car, const Road& road);

// Where the car's straight ideal path starts: the CG's road position and heading (the origin
// heading +x unless a pre-braking phase moved it; docs/design.md §6).
struct RoadPose {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
};

// Every wheel at its own surface's μmax from v0 to v_stop along the straight path, each wheel's
// share of the braking force its static load (docs/design.md §6 and §9):
//   d(v²)/dx = −2 g Σ_i (Fz0_i / m g) μmax_i(x + x_i, y_i),
// integrated in steps of 1 cm (exact between surface edges), the deceleration capped at g a/h,
// where the rear axle lifts (a high CG: μ h > a).
double CarIdealStoppingDistance(const CarDef& car, const Road& road, double v0_mps,
                                double v_stop_mps, const RoadPose& start = {});

// The static tipping angles of the rigid car (docs/design.md §9, "Lift-off and overturning"):
// rolled by atan(t/(2h)) on its outer wheels, or pitched by atan(a/h) nose down over the front
// axle (atan(b/h) nose up over the rear), the whole car's CG stands over the contact line and
// gravity carries it on over. A run ends overturned once the body's roll or pitch passes them.
struct TippingAngles {
  double roll_rad = 0.0, pitch_nose_down_rad = 0.0, pitch_nose_up_rad = 0.0;
};
TippingAngles TippingAnglesOf(const CarDef& car);
bool PastTippingAngle(const TippingAngles& t, const CarState& s);
inline bool PastTippingAngle(const CarDef& car, const CarState& s) {
  return PastTippingAngle(TippingAnglesOf(car), s);
}

// When the brakes come on (docs/design.md §9, "Driving and steady state"). Until then the car
// drives with its brakes off and the ABS idle: the powertrain holds the target speed and the
// driver steers; at the onset, a control instant, the clutch opens (no drive torque), the
// controllers and the ECU start, and every metric counts from there.
enum class BrakeStartCondition { kTime, kSteadyState };
const std::vector<std::string>& BrakeStartConditionNames();  // "time", "steady_state"
struct BrakeStartDef {
  double start_s = 0.0;  // brake.start_s: the earliest onset (0 and "time": brakes on from t = 0)
  // brake.start_condition: "time" (at start_s) or "steady_state" (after start_s, once the steady
  // state below has held for steady_hold_s).
  BrakeStartCondition condition = BrakeStartCondition::kTime;
  // brake.steady_speed_tolerance: |v − v_target| ≤ this · v_target (a driven car only).
  double steady_speed_tolerance = 0.01;
  // brake.steady_lateral_tolerance: |a_y − v_target²/R| ≤ this · v_target²/R (the steady turn
  // only); 0.02 is ISO 7975's 2 % band as this project reads it (scenes/README.md).
  double steady_lateral_tolerance = 0.02;
  double steady_hold_s = 1.0;  // brake.steady_hold_s: how long both must hold
};
void ValidateBrakeStartDef(const BrakeStartDef& def);  // throws ConfigError
inline bool HasPreBraking(const BrakeStartDef& def) {
  return def.start_s > 0.0 || def.condition == BrakeStartCondition::kSteadyState;
}

// The steady-state test of BrakeStartDef, fed once per physics step with the car's speed and
// lateral acceleration; a target of 0 (or NaN) is not checked.
class SteadyStateMonitor {
 public:
  SteadyStateMonitor(const BrakeStartDef& def, double speed_target_mps, double lateral_target_mps2)
      : def_(def), v_(speed_target_mps), ay_(lateral_target_mps2) {}
  // True once both have been inside their bands for steady_hold_s without a break.
  bool Add(double speed_mps, double lateral_mps2, double step_s);
  double held_s() const { return held_s_; }

 private:
  BrakeStartDef def_;
  double v_, ay_;
  double held_s_ = 0.0;
};

// What the car's run adds to the quarter car's RunDef: the driver (open-loop steering, the lane
// keeper or the steady turn), the ABS's axle strategy, the powertrain, the brake onset and ESC.
struct CarRunDef {
  SteeringDef steering;
  DriverDef driver;
  AxleStrategyDef strategy;
  PowertrainDef powertrain;
  BrakeStartDef brake_start;
  // [esc]: when enabled, the ESC computes at every control instant, before and after brake
  // onset (docs/design.md §11, "ESC"). Before onset its torques are the brakes'; while the ABS
  // brakes, it relieves the wheel across the axle from the one it would brake (it never asks a
  // wheel for more than its ABS allows).
  EscDef esc;
};

// The car's braking run one control period at a time: BrakingSession's contract (run.h) for the
// car. `loops[i]` brakes wheel i; every loop's physics_step_s must be the plant's step and every
// loop's control period wheel fl's (the ECU samples the four wheels at one instant; else
// std::invalid_argument); the strategy combines their torques before the brakes. The plant,
// loops and road are the caller's and must outlive the session.
class CarBrakingSession {
 public:
  CarBrakingSession(CarPlant& plant, const std::array<ControlLoop*, kCarWheels>& loops,
                    const CarRunDef& car_run, const CarDef& car, const Road& road,
                    const RunDef& def, TraceSink* sink = nullptr);
  CarBrakingSession(const CarBrakingSession&) = delete;
  CarBrakingSession& operator=(const CarBrakingSession&) = delete;
  ~CarBrakingSession();

  // What each wheel's controller is given at the control instant the next Step starts with
  // (fl, fr, rl, rr): under sensors.oracle the wheel's true ω and its hub's true speed, else the
  // wheel sensor's ω and the one v̂ (docs/design.md §10).
  const std::array<BrakeMeasurement, kCarWheels>& measurements() const;
  const CarState& state() const;
  bool done() const;
  // Whether the brakes are on: false during a pre-braking phase (BrakeStartDef), whose Steps
  // call no control loop, so an external command (config/scene_session.h) has no effect there.
  bool braking() const;
  // One control period (BrakingSession::Step); the driver steers at every physics step.
  void Step();
  // Σ over the four wheels of Σ (λ − λd)² h over the active window so far (the pooled
  // slip_rms_error's integrand).
  double slip_error_sq_s() const;
  const TraceTable& trace() const;  // the rows so far (columns only if a sink takes them)
  const RunResult& result() const;  // once done, else std::logic_error
  RunResult TakeResult();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs to the stop rule (the CG's speed at def.stop_speed_mps, interpolated): CarBrakingSession
// stepped until done. The rows go to RunResult.trace, or to `sink` if given (RunBraking's
// contract). Throws std::runtime_error on a non-finite state or a braked wheel spinning
// backwards.
RunResult RunCarBraking(CarPlant& plant, const std::array<ControlLoop*, kCarWheels>& loops,
                        const CarRunDef& car_run, const CarDef& car, const Road& road,
                        const RunDef& def, TraceSink* sink = nullptr);

}  // namespace brakelab

#endif  // BRAKELAB_SIM_CAR_RUN_H_
