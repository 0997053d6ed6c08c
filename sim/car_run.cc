#include "brakelab/sim/car_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>

#include "brakelab/common/config_error.h"
#include "brakelab/controller/speed_estimator.h"
#include "brakelab/controller/surface_identifier.h"
#include "brakelab/sim/session_step.h"
#include "brakelab/sim/slip_metrics.h"

namespace brakelab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 180.0 / std::numbers::pi;
// A braked wheel never turns against its hub's motion; Bullet's brake motor, a velocity
// constraint solved in 6 iterations, holds a sliding wheel at ω = 0 to a few mm/s of rim speed.
constexpr double kBackwardsRimSpeedMps = 0.01;

struct BodyInputs {
  double steer_rad = 0.0;
  double v_est_mps = 0.0;  // the speed the ECU used (the CG's true speed under sensors.oracle)
};
// One list each for the body's and a wheel's columns: the header and the rows both read it.
struct CarColumn {
  const char* name;
  double (*value)(const CarState& s, const BodyInputs& in);
};
const CarColumn kBodyColumns[] = {
    {"t_s", [](const CarState& s, const BodyInputs&) { return s.t_s; }},
    {"x_m", [](const CarState& s, const BodyInputs&) { return s.x_m; }},
    {"y_m", [](const CarState& s, const BodyInputs&) { return s.y_m; }},
    {"v_mps", [](const CarState& s, const BodyInputs&) { return s.speed_mps; }},
    {"vx_mps", [](const CarState& s, const BodyInputs&) { return s.vx_mps; }},
    {"vy_mps", [](const CarState& s, const BodyInputs&) { return s.vy_mps; }},
    {"yaw_deg", [](const CarState& s, const BodyInputs&) { return s.yaw_rad * kDeg; }},
    {"yaw_rate_degps",
     [](const CarState& s, const BodyInputs&) { return s.yaw_rate_radps * kDeg; }},
    {"pitch_deg", [](const CarState& s, const BodyInputs&) { return s.pitch_rad * kDeg; }},
    {"roll_deg", [](const CarState& s, const BodyInputs&) { return s.roll_rad * kDeg; }},
    {"steer_deg", [](const CarState&, const BodyInputs& in) { return in.steer_rad * kDeg; }},
    {"v_est_mps", [](const CarState&, const BodyInputs& in) { return in.v_est_mps; }},
};

struct WheelInputs {
  double slip_ref = 0.0;
  ControllerDiagnostics diag;
  double pressure_pa = 0.0, valve = 0.0;  // a hydraulic brake's (trace only)
};
struct WheelColumn {
  const char* name;
  double (*value)(const CarWheelState& w, const WheelInputs& in);
};
const WheelColumn kWheelColumns[] = {
    {"omega_radps", [](const CarWheelState& w, const WheelInputs&) { return w.omega_radps; }},
    {"slip", [](const CarWheelState& w, const WheelInputs&) { return w.slip; }},
    {"slip_ref", [](const CarWheelState&, const WheelInputs& in) { return in.slip_ref; }},
    {"slip_opt_true", [](const CarWheelState& w, const WheelInputs&) { return w.optimal_slip; }},
    {"slip_angle_deg",
     [](const CarWheelState& w, const WheelInputs&) { return w.slip_angle_rad * kDeg; }},
    {"mu", [](const CarWheelState& w, const WheelInputs&) { return w.mu; }},
    {"fx_n", [](const CarWheelState& w, const WheelInputs&) { return w.fx_n; }},
    {"fy_n", [](const CarWheelState& w, const WheelInputs&) { return w.fy_n; }},
    {"fz_n", [](const CarWheelState& w, const WheelInputs&) { return w.fz_n; }},
    {"brake_torque_nm",
     [](const CarWheelState& w, const WheelInputs&) { return w.brake_torque_nm; }},
    {"slip_rate_est",
     [](const CarWheelState&, const WheelInputs& in) {
       return in.diag.valid ? in.diag.slip_rate : kNaN;
     }},
    {"theta_hat",
     [](const CarWheelState&, const WheelInputs& in) {
       return in.diag.valid && in.diag.g != 0.0 ? in.diag.theta_hat : kNaN;
     }},
    {"d_hat",
     [](const CarWheelState&, const WheelInputs& in) {
       return in.diag.valid && in.diag.g != 0.0 ? in.diag.d_hat : kNaN;
     }},
};

// Each wheel's, after kWheelColumns, under brake.type = "hydraulic" (controller/README.md,
// "Hydraulic brakes"): a torque brake's trace keeps its columns.
const WheelColumn kHydraulicWheelColumns[] = {
    {"pressure_pa", [](const CarWheelState&, const WheelInputs& in) { return in.pressure_pa; }},
    {"valve", [](const CarWheelState&, const WheelInputs& in) { return in.valve; }},
};

// After every wheel's columns with ESC on (controller/esc.h).
struct EscColumn {
  const char* name;
  double (*value)(const EscOutput& e);
};
const EscColumn kEscColumns[] = {
    {"esc_yaw_rate_ref_degps", [](const EscOutput& e) { return e.yaw_rate_ref_radps * kDeg; }},
    {"esc_sideslip_deg", [](const EscOutput& e) { return e.sideslip_rad * kDeg; }},
    {"esc_moment_nm", [](const EscOutput& e) { return e.moment_nm; }},
};

// State s and the inputs as one trace row, into `out` (resized to it).
void WriteRow(const CarState& s, const BodyInputs& body,
              const std::array<WheelInputs, kCarWheels>& in, bool hydraulic, const EscOutput* esc,
              std::vector<double>& out) {
  // Sized once and written in place: a row is about a hundred columns every period.
  const size_t per_wheel =
      std::size(kWheelColumns) + (hydraulic ? std::size(kHydraulicWheelColumns) : 0);
  out.resize(std::size(kBodyColumns) + kCarWheels * per_wheel + (esc ? std::size(kEscColumns) : 0));
  double* o = out.data();
  for (const CarColumn& c : kBodyColumns) *o++ = c.value(s, body);
  for (int i = 0; i < kCarWheels; ++i) {
    for (const WheelColumn& c : kWheelColumns) *o++ = c.value(s.wheels[i], in[i]);
    if (!hydraulic) continue;
    for (const WheelColumn& c : kHydraulicWheelColumns) *o++ = c.value(s.wheels[i], in[i]);
  }
  if (esc) {
    for (const EscColumn& c : kEscColumns) *o++ = c.value(*esc);
  }
}

// The run's trace rows: appended to the result's table, or handed to the caller's sink.
class CarTrace {
 public:
  CarTrace(TraceTable& kept, TraceSink* sink) : kept_(kept), sink_(sink) {
    if (sink_) sink_->Columns(kept_.columns);
  }
  void Add(const std::vector<double>& row) {
    last_t_s_ = row[0];  // kBodyColumns: t_s
    if (sink_) {
      sink_->Row(row);
    } else {
      kept_.values.insert(kept_.values.end(), row.begin(), row.end());
    }
  }
  double last_t_s() const { return last_t_s_; }

 private:
  TraceTable& kept_;
  TraceSink* sink_;
  double last_t_s_ = kNaN;
};

void RequireFinite(const CarState& s, const std::string& plant) {
  bool ok = std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.speed_mps) &&
            std::isfinite(s.yaw_rad) && std::isfinite(s.yaw_rate_radps);
  for (const CarWheelState& w : s.wheels) {
    ok = ok && std::isfinite(w.omega_radps) && std::isfinite(w.fx_n) && std::isfinite(w.fy_n) &&
         std::isfinite(w.fz_n);
  }
  if (!ok) {
    std::ostringstream os;
    os << plant << " plant: the car's state became non-finite at t = " << s.t_s << " s";
    throw std::runtime_error(os.str());
  }
}

// The CG's velocity in the road frame.
std::array<double, 2> RoadVelocity(const CarState& s) {
  const double c = std::cos(s.yaw_rad), sn = std::sin(s.yaw_rad);
  return {s.vx_mps * c - s.vy_mps * sn, s.vx_mps * sn + s.vy_mps * c};
}

}  // namespace

const std::vector<std::string>& BrakeStartConditionNames() {
  static const std::vector<std::string> names = {"time", "steady_state"};
  return names;
}

void ValidateBrakeStartDef(const BrakeStartDef& d) {
  RequireNonNegative(d.start_s, "brake.start_s");
  RequireInRange(d.steady_speed_tolerance, 1e-6, 0.5, "brake.steady_speed_tolerance");
  RequireInRange(d.steady_lateral_tolerance, 1e-6, 0.5, "brake.steady_lateral_tolerance");
  RequireNonNegative(d.steady_hold_s, "brake.steady_hold_s");
}

bool SteadyStateMonitor::Add(double speed_mps, double lateral_mps2, double step_s) {
  bool inside = true;
  if (v_ > 0.0) inside = std::abs(speed_mps - v_) <= def_.steady_speed_tolerance * v_;
  if (ay_ != 0.0 && std::isfinite(ay_)) {
    inside =
        inside && std::abs(lateral_mps2 - ay_) <= def_.steady_lateral_tolerance * std::abs(ay_);
  }
  held_s_ = inside ? held_s_ + step_s : 0.0;
  // Half a step of slack: held_s_ is a sum of steps, not a multiple of them to the last bit.
  return inside && held_s_ >= def_.steady_hold_s - 0.5 * step_s;
}

TippingAngles TippingAnglesOf(const CarDef& car) {
  const double a = car.cg_to_front_axle_m, b = car.wheelbase_m - a, h = car.cg_height_m;
  return {std::atan2(0.5 * car.track_width_m, h), std::atan2(a, h), std::atan2(b, h)};
}

bool PastTippingAngle(const TippingAngles& t, const CarState& s) {
  return std::abs(s.roll_rad) > t.roll_rad || s.pitch_rad > t.pitch_nose_down_rad ||
         -s.pitch_rad > t.pitch_nose_up_rad;
}

std::vector<std::string> CarTraceColumns(bool hydraulic, bool esc) {
  std::vector<std::string> out;
  for (const CarColumn& c : kBodyColumns) out.emplace_back(c.name);
  for (int i = 0; i < kCarWheels; ++i) {
    for (const WheelColumn& c : kWheelColumns) {
      out.push_back(std::string(kCarWheelNames[i]) + "_" + c.name);
    }
    if (!hydraulic) continue;
    for (const WheelColumn& c : kHydraulicWheelColumns) {
      out.push_back(std::string(kCarWheelNames[i]) + "_" + c.name);
    }
  }
  if (esc) {
    for (const EscColumn& c : kEscColumns) out.emplace_back(c.name);
  }
  return out;
}

EscVehicle EscVehicleOf(const CarDef& car, const Road& road) {
  const CarMassProperties p = DeriveMassProperties(car);
  const double slope = road.TireAt(0.0, 0.0).MuSlope(0.0);
  EscVehicle v;
  v.mass_kg = car.mass_kg;
  v.a_m = p.a_m;
  v.b_m = p.b_m;
  v.track_m = car.track_width_m;
  v.wheel_radius_m = car.wheel_radius_m;
  v.yaw_inertia_kgm2 = p.total_yaw_inertia_kgm2;
  v.gravity_mps2 = car.gravity_mps2;
  v.front_cornering_stiffness_nprad =
      (p.static_fz_n[kFrontLeft] + p.static_fz_n[kFrontRight]) * slope * GripScale(car, kFrontLeft);
  v.rear_cornering_stiffness_nprad =
      (p.static_fz_n[kRearLeft] + p.static_fz_n[kRearRight]) * slope * GripScale(car, kRearLeft);
  return v;
}

double CarIdealStoppingDistance(const CarDef& car, const Road& road, double v0_mps,
                                double v_stop_mps, const RoadPose& start) {
  const CarMassProperties p = DeriveMassProperties(car);
  const double weight = car.mass_kg * car.gravity_mps2;
  double v2 = v0_mps * v0_mps;
  const double v2_stop = v_stop_mps * v_stop_mps;
  constexpr double kDx = 0.01;
  double x = 0.0;
  const double c = std::cos(start.yaw_rad), sn = std::sin(start.yaw_rad);
  // The deceleration at the middle of the step from x.
  auto decel_at = [&](double x_m) {
    double decel = 0.0;
    for (int i = 0; i < kCarWheels; ++i) {
      // Hub i along the straight line from the start pose.
      const double along = x_m + 0.5 * kDx + p.hub_x_m[i], across = p.hub_y_m[i];
      const TireModel& t =
          road.TireAt(start.x_m + c * along - sn * across, start.y_m + sn * along + c * across);
      decel += p.static_fz_n[i] / weight * car.gravity_mps2 * t.MuMax() * GripScale(car, i);
    }
    // Past g a/h the rear axle lifts and the car pitches over (docs/design.md §9, "Lift-off and
    // overturning"): no stop on the wheels is faster.
    return std::min(decel, car.gravity_mps2 * p.a_m / car.cg_height_m);
  };
  // A one-surface road gives every step the same deceleration: computed once.
  const bool uniform = road.is_uniform();
  const double uniform_decel_mps2 = uniform ? decel_at(0.0) : 0.0;
  while (v2 > v2_stop) {
    const double decel = uniform ? uniform_decel_mps2 : decel_at(x);
    if (!(decel > 0.0)) return std::numeric_limits<double>::infinity();
    const double fall = 2.0 * decel * kDx;
    if (v2 - fall <= v2_stop) return x + (v2 - v2_stop) / (2.0 * decel);
    v2 -= fall;
    x += kDx;
  }
  return x;
}

// Everything the car's run keeps between physics steps: RunCarBraking's locals, step by step.
struct CarBrakingSession::Impl {
  Impl(CarPlant& p, const std::array<ControlLoop*, kCarWheels>& l, const CarRunDef& cr,
       const CarDef& c, const Road& rd, const RunDef& d, TraceSink* sink)
      : plant(p),
        loops(l),
        car_run((ValidateAxleStrategyDef(cr.strategy), ValidateBrakeStartDef(cr.brake_start), cr)),
        car(c),
        road(rd),
        def(d),
        speed(car_run.powertrain, car),
        driver(car_run.driver, car_run.steering, car.wheelbase_m, speed.target_speed_mps()),
        h(plant.step_s()),
        wall_start((ValidateRunDef(def, h), std::chrono::steady_clock::now())),
        output_every(std::lround(def.output_period_s / h)),
        max_steps(std::lround(std::ceil(def.max_time_s / h))),
        control_every(loops[0]->steps_per_period()),
        ts(control_every * h) {
    // The ECU samples every wheel at one instant (docs/design.md §10).
    for (const ControlLoop* loop : loops) {
      if (loop->steps_per_period() != control_every) {
        throw std::invalid_argument(
            "RunCarBraking: every wheel's control loop must have the control period of wheel fl");
      }
    }
    sum.plant = plant.Name();
    sum.controller = loops[0]->controller().Name();
    if (car_run.esc.enabled) esc_ctl.emplace(car_run.esc, EscVehicleOf(car, road));
    TraceTable& table = result.trace;
    table.columns = CarTraceColumns(hydraulic, esc_ctl.has_value());
    // Reserve (address space only, touched as rows arrive) so the trace never moves while
    // growing.
    if (!sink) {
      table.values.reserve(table.columns.size() * static_cast<size_t>(std::min<long>(
                                                      max_steps / output_every + 2, 1 << 20)));
    }
    trace.emplace(table, sink);
    driver.Reset();
    s = plant.State();
    v_road = RoadVelocity(s);
    sum.wheels.resize(kCarWheels);
    for (int i = 0; i < kCarWheels; ++i) sum.wheels[i].name = std::string(kCarWheelNames[i]);
    if (!HasPreBraking(car_run.brake_start)) {
      BeginBraking();
      if (!done) PrepareMeasurement();
      return;
    }
    // Driving before the brakes come on (docs/design.md §9, "Driving and steady state"): the
    // steady state is the target speed of a driven car and the steady turn's v²/R.
    sum.onset.pre_braking = true;
    const double v_target = speed.target_speed_mps();
    const double radius = driver.turn_radius_m();
    monitor.emplace(car_run.brake_start,
                    car_run.powertrain.drive != DriveAxle::kNone ? v_target : 0.0,
                    radius != 0.0 ? v_target * v_target / radius : 0.0);
    speed.Reset();
    v_road = RoadVelocity(s);
    body = {0.0, s.speed_mps};
    SetWheelInputs();
    AddFirstRow();
    done = max_steps <= 0;
    if (done) Finish();
  }

  // Each wheel's slip reference and valve at the state now, on the controllers' clock.
  void SetWheelInputs() {
    for (int i = 0; i < kCarWheels; ++i) {
      in[i].slip_ref =
          EvaluateSlipReference(def.reference, s.t_s - onset_t, ReferenceSlip(i, s.wheels[i]))
              .value;
      if (const HydraulicModulator* hm = loops[i]->hydraulic()) {
        in[i].valve = static_cast<double>(hm->valve());
      }
    }
  }

  // The trace's row at t = 0.
  void AddFirstRow() {
    body.steer_rad = car_run.driver.type == DriverType::kOpenLoop
                         ? SteeringAngleAt(car_run.steering, s.t_s)
                         : 0.0;
    WriteRow(s, body, in, hydraulic, EscOut(), prev_row);
    trace->Add(prev_row);
  }

  // The brakes come on at this control instant: the clutch opens, the controllers and the ECU
  // start from the state now, and the metrics count from here (docs/design.md §6). At t = 0 (no
  // pre-braking phase) this also writes the trace's first row.
  void BeginBraking() {
    braking = true;
    onset_step = step;
    onset_t = s.t_s;
    if (sum.onset.pre_braking) {
      plant.SetDriveTorque({});
      driver.BrakeOnset();
      RunSummary::BrakeOnset& o = sum.onset;
      o.reached = true;
      o.t_s = s.t_s;
      o.speed_mps = s.speed_mps;
      o.lateral_accel_mps2 = lateral_accel_mps2;
      o.drive_torque_nm = speed.total_torque_nm();
      o.x_m = s.x_m;
      o.y_m = s.y_m;
      o.yaw_deg = s.yaw_rad * kDeg;
      onset_pose = {s.x_m, s.y_m, s.yaw_rad};
    }
    for (ControlLoop* loop : loops) loop->Reset();
    strategy.Reset();
    yaw0 = s.yaw_rad;
    sum.ideal_distance_m =
        CarIdealStoppingDistance(car, road, s.speed_mps, def.stop_speed_mps, onset_pose);
    // The ECU's inputs (docs/design.md §10): under sensors.oracle each wheel's true ω and its
    // hub's true speed; else the four wheel sensors' ω, and each wheel's ground speed from v̂
    // at the CG, the yaw-rate sensor and the steer angle. Under reference.type = "identified" each
    // wheel its own identifier.
    if (!def.sensors.oracle) {
      SensorDef sensors = def.sensors;
      for (ControlLoop* loop : loops)
        sensors.re_anchor = sensors.re_anchor && loop->controller().IsAbs();
      ecu.emplace(sensors, kCarWheels, def.sensors.wheel_radius_m);
      ecu->Reset(s.t_s, TrueOmegas());
    }
    if (def.reference.type == SlipReferenceType::kIdentified) {
      for (int i = 0; i < kCarWheels; ++i) {
        identifiers.emplace_back(def.reference.identifier, i);
      }
      wheel_loads.emplace(def.reference.identifier.load_transfer,
                          def.reference.identifier.normal_load_n);
    }
    v_at_tick = s.speed_mps;
    const double steer_now = body.steer_rad;
    body = {steer_now, s.speed_mps};
    SetWheelInputs();
    if (!sum.onset.pre_braking) AddFirstRow();
    prev_speed = s.speed_mps;
    done = !(s.speed_mps > def.stop_speed_mps) || step >= max_steps;
    if (done) Finish();
  }

  // One physics step before braking: the driver steers, the powertrain drives, the brakes and
  // the controllers are idle; the trace goes on, the metrics do not count.
  void DriveStep() {
    const double steer = driver.Steer(s, h);
    plant.SetDriveTorque(speed.Torques(s, h));
    // Before onset no brake acts but the ESC's.
    plant.Advance(esc_ctl ? esc_ctl->output().torque_nm : std::array<double, kCarWheels>{}, steer);
    ++step;
    const double yaw_before = s.yaw_rad;
    s = plant.State();
    RequireFinite(s, sum.plant);
    body.v_est_mps = s.speed_mps;
    MeasureLateralAcceleration(yaw_before);
    steady = monitor->Add(s.speed_mps, lateral_accel_mps2, h);
    for (int i = 0; i < kCarWheels; ++i) {
      in[i].slip_ref =
          EvaluateSlipReference(def.reference, s.t_s, ReferenceSlip(i, s.wheels[i])).value;
    }
    body.steer_rad = steer;
    WriteRow(s, body, in, hydraulic, EscOut(), row);
    prev_row = row;
    if (s.support_lost || PastTippingAngle(tipping, s)) {
      overturned = true;
      done = true;
      return;
    }
    if (step % output_every == 0) trace->Add(row);
    if (step >= max_steps) done = true;
  }

  // The lateral acceleration of the CG (ISO 8855: along the body's y), from the change of its
  // road-frame velocity over the step at the step's mean heading.
  void MeasureLateralAcceleration(double yaw_before) {
    const std::array<double, 2> v_now = RoadVelocity(s);
    const double psi = 0.5 * (yaw_before + s.yaw_rad);
    lateral_accel_mps2 =
        (-(v_now[0] - v_road[0]) * std::sin(psi) + (v_now[1] - v_road[1]) * std::cos(psi)) / h;
    v_road = v_now;
  }

  const EscOutput* EscOut() const { return esc_ctl ? &esc_ctl->output() : nullptr; }

  // What the ESC reads (controller/esc.h): the yaw rate, the lateral acceleration and the steer
  // angle as the plant has them; under sensors.oracle the CG's true v_x and each wheel's true
  // slip, else the ECU's v̂ once it runs (before onset: the fastest unbraked wheel's speed carried
  // to the CG) and each wheel's slip from its ω and that speed carried to its hub.
  //
  // While the ABS brakes, the ESC brakes no wheel itself (RelieveForEsc takes its torque off the
  // wheel across the axle), so no wheel's slip limits it: every slip reads 0 then.
  EscInputs EscInputsNow() const {
    EscInputs e;
    e.yaw_rate_radps = s.yaw_rate_radps;
    e.lateral_accel_mps2 = lateral_accel_mps2;
    e.steer_rad = s.wheels[kFrontLeft].steer_rad;
    if (def.sensors.oracle) {
      e.speed_mps = s.vx_mps;
      for (int i = 0; i < kCarWheels; ++i) e.slip[i] = braking ? 0.0 : s.wheels[i].slip;
      return e;
    }
    const double r = s.yaw_rate_radps, radius = car.wheel_radius_m;
    if (ecu) {
      e.speed_mps = ecu->v_mps();
    } else {
      double v = 0.0;
      for (int i = 0; i < kCarWheels; ++i) {
        if (esc_ctl->output().torque_nm[i] > 0.0) continue;
        // The hub formula below solved for the CG's speed (the body's v_y taken as 0).
        const double d = s.wheels[i].steer_rad;
        v = std::max(
            v, (s.wheels[i].omega_radps * radius - r * mp.hub_x_m[i] * std::sin(d)) / std::cos(d) +
                   r * mp.hub_y_m[i]);
      }
      e.speed_mps = v;
    }
    if (braking) return e;
    for (int i = 0; i < kCarWheels; ++i) {
      const double d = s.wheels[i].steer_rad;
      const double hub =
          (e.speed_mps - r * mp.hub_y_m[i]) * std::cos(d) + r * mp.hub_x_m[i] * std::sin(d);
      e.slip[i] = hub > 1.0 ? 1.0 - s.wheels[i].omega_radps * radius / hub : 0.0;
    }
    return e;
  }

  // While the ABS brakes, the ESC's torque on a wheel is taken off the wheel across its axle
  // instead (the same yaw moment to first order, and no wheel is asked for more than its ABS
  // allows: docs/design.md §11, "ESC and ABS").
  void RelieveForEsc(std::array<double, kCarWheels>& applied) const {
    const std::array<double, kEscWheels>& t = esc_ctl->output().torque_nm;
    for (int i = 0; i < kCarWheels; ++i) {
      if (!(t[i] > 0.0)) continue;
      const int across = i ^ 1;  // fl ↔ fr, rl ↔ rr
      applied[across] = std::max(0.0, applied[across] - t[i]);
    }
  }

  // At a control instant before braking: whether the brakes come on now (BrakeStartDef).
  bool BrakesComeOn() const {
    const BrakeStartDef& b = car_run.brake_start;
    if (s.t_s < b.start_s - 0.5 * h) return false;
    return b.condition == BrakeStartCondition::kTime || steady;
  }

  std::span<const double> TrueOmegas() {
    for (int i = 0; i < kCarWheels; ++i) omega_true[i] = s.wheels[i].omega_radps;
    return std::span<const double>(omega_true);
  }
  double ReferenceSlip(int i, const CarWheelState& w) const {
    return identifiers.empty() ? w.optimal_slip : identifiers[i].optimal_slip();
  }
  // A spell in the air counts once it lasts kAirMinDuration_s (the whole spell then).
  void EndAirSpell(int i) {
    if (airborne_for[i] >= kAirMinDuration_s) sum.wheels[i].air_time_s += airborne_for[i];
    airborne_for[i] = 0.0;
  }

  // At a control instant, before the controllers compute: the ECU samples its sensors, the
  // identifiers update, and each wheel's measurement is assembled.
  void PrepareMeasurement() {
    if (!braking) {
      if (!BrakesComeOn()) {
        if (esc_ctl) esc_ctl->Compute(EscInputsNow(), ts);
        return;
      }
      BeginBraking();
      if (done) return;
    }
    if (ecu) {
      ecu->Sample(s.t_s, (s.speed_mps - v_at_tick) / ts, s.yaw_rate_radps, s.wheels[0].steer_rad,
                  ts);
      v_at_tick = s.speed_mps;
      for (int i = 0; i < kCarWheels; ++i) {
        omega_used[i] = ecu->omega_radps(i);
        loops[i]->Release(ecu->released_wheel() == i, ecu->settle_time_s(i));
      }
      body.v_est_mps = ecu->v_mps();
    } else {
      for (int i = 0; i < kCarWheels; ++i) omega_used[i] = s.wheels[i].omega_radps;
    }
    // The ESC reads this instant's sample (its v̂ and wheel speeds), as the controllers do.
    if (esc_ctl) esc_ctl->Compute(EscInputsNow(), ts);
    for (int i = 0; i < kCarWheels; ++i) {
      const CarWheelState& w = s.wheels[i];
      // The oracle: the wheel centre's true speed along its heading; the ECU's estimate of it
      // from v̂, the yaw rate and the steer angle.
      const double v_used = ecu ? ecu->wheel_speed_mps(i) : w.hub_speed_mps;
      if (!identifiers.empty()) {
        // The brake's mean torque over the period, after the axle strategy (eq. 1 integrated
        // over the period needs it).
        identifiers[i].Update(torque_impulse_nms[i] / ts, omega_used[i], v_used, ts,
                              loops[i]->paused());
        torque_impulse_nms[i] = 0.0;
      }
      // The controllers' clock, like the metrics', starts at brake onset.
      const SlipReferenceValue ref =
          EvaluateSlipReference(def.reference, s.t_s - onset_t, ReferenceSlip(i, w));
      BrakeMeasurement& mi = m[i];
      mi.t_s = s.t_s - onset_t;
      mi.omega_radps = omega_used[i];
      mi.v_mps = v_used;
      mi.brake_torque_nm = loops[i]->torque_nm();
      mi.slip_ref = ref.value;
      mi.slip_ref_rate = ref.rate;
      mi.slip_ref_accel = ref.accel;
      mi.held = loops[i]->Prepare(mi) ? 1.0 : 0.0;
    }
    if (wheel_loads) {
      // The identifiers' loads for the next period, from their own summed tyre force.
      double force_n = 0.0;
      for (const SurfaceIdentifier& id : identifiers) force_n += id.tyre_force_n();
      wheel_loads->Advance(force_n, ts);
      for (int i = 0; i < kCarWheels; ++i) identifiers[i].SetNormalLoad(wheel_loads->load_n(i));
    }
  }

  // One physics step: each wheel's loop (reading its measurement at its control instants only)
  // → the axle strategy → the plant, then the guards, the metrics and the trace.
  void PhysicsStep() {
    if (!braking) {
      DriveStep();
      return;
    }
    std::array<double, kCarWheels> tb{};
    for (int i = 0; i < kCarWheels; ++i) {
      tb[i] = loops[i]->Advance(m[i]);
      in[i].diag = loops[i]->controller().Diagnostics();
      if (const HydraulicModulator* hm = loops[i]->hydraulic()) {
        in[i].pressure_pa = hm->pressure_pa();
        in[i].valve = static_cast<double>(hm->valve());
      }
    }
    const double steer = driver.Steer(s, h);
    std::array<double, kCarWheels> applied =
        strategy.Apply(tb, s.t_s - onset_t, s.yaw_rate_radps, s.wheels[kFrontLeft].steer_rad, h);
    if (esc_ctl) RelieveForEsc(applied);
    plant.Advance(applied, steer);
    ++step;
    const double yaw_before = s.yaw_rad;
    s = plant.State();
    if (esc_ctl) MeasureLateralAcceleration(yaw_before);
    // The torque each brake delivered over the step (a wheel at rest is held with less than the
    // commanded capacity).
    for (int i = 0; i < kCarWheels; ++i) torque_impulse_nms[i] += s.wheels[i].brake_torque_nm * h;
    RequireFinite(s, sum.plant);
    if (ecu) {
      ecu->Observe(s.t_s, TrueOmegas(), applied);
    } else {
      body.v_est_mps = s.speed_mps;
    }
    distance += 0.5 * (prev_speed + s.speed_mps) * h;
    prev_speed = s.speed_mps;
    const bool window = in_window && s.speed_mps >= def.metrics_end_speed_mps;
    if (!window) in_window = false;
    for (int i = 0; i < kCarWheels; ++i) {
      const CarWheelState& w = s.wheels[i];
      // A braked wheel on the ground never turns against its hub's motion (a spinning car's
      // wheels may roll backwards with their hubs, and a lifted or released wheel turns freely:
      // not faults).
      if (w.omega_radps * car.wheel_radius_m < -kBackwardsRimSpeedMps &&
          w.hub_speed_mps > kBackwardsRimSpeedMps && w.fz_n > 0.0 && w.brake_torque_nm > 0.0) {
        std::ostringstream os;
        os << sum.plant << " plant: wheel " << kCarWheelNames[i]
           << " spins backwards against its hub's forward motion (omega = " << w.omega_radps
           << " rad/s) at t = " << s.t_s << " s; the result would be wrong";
        throw std::runtime_error(os.str());
      }
      in[i].slip_ref =
          EvaluateSlipReference(def.reference, s.t_s - onset_t, ReferenceSlip(i, w)).value;
      WheelSummary& ws = sum.wheels[i];
      ws.peak_brake_torque_nm = std::max(ws.peak_brake_torque_nm, w.brake_torque_nm);
      sum.peak_brake_torque_nm = std::max(sum.peak_brake_torque_nm, w.brake_torque_nm);
      fz_sum[i] += w.fz_n;
      if (w.fz_n == 0.0) {
        airborne_for[i] += h;
      } else {
        EndAirSpell(i);
      }
      if (window) {
        metrics[i].Add(s.t_s - onset_t, h, w.slip, in[i].slip_ref);
        activity[i].Add(h, w.brake_torque_nm, loops[i]->valve());
      }
    }
    sum.max_yaw_rate_degps = std::max(sum.max_yaw_rate_degps, std::abs(s.yaw_rate_radps) * kDeg);
    sum.max_pitch_deg = std::max(sum.max_pitch_deg, std::abs(s.pitch_rad) * kDeg);
    sum.max_roll_deg = std::max(sum.max_roll_deg, std::abs(s.roll_rad) * kDeg);
    body.steer_rad = steer;
    WriteRow(s, body, in, hydraulic, EscOut(), row);
    // An overturned car ends the run where it happened (docs/design.md §9, "Lift-off and
    // overturning"): nothing after it is a braking result.
    if (s.support_lost || PastTippingAngle(tipping, s)) {
      overturned = true;
      prev_row = row;
      done = true;
      return;
    }

    if (s.speed_mps <= def.stop_speed_mps) {
      // Interpolate every column at the crossing of the stop speed within this step.
      const double pv = prev_row[kVCol], v = row[kVCol];
      const double wgt = (pv - def.stop_speed_mps) / (pv - v);
      for (size_t c = 0; c < row.size(); ++c) row[c] = prev_row[c] + wgt * (row[c] - prev_row[c]);
      trace->Add(row);
      sum.stopped = true;
      sum.stopping_time_s = row[kTCol] - onset_t;
      sum.stopping_distance_m = distance - (1.0 - wgt) * 0.5 * (pv + v) * h;
      done = true;
      return;
    }
    for (int i = 0; i < kCarWheels; ++i) {
      const CarWheelState& w = s.wheels[i];
      // The regulations' threshold is the vehicle's speed; the 5 % is of the wheel's own.
      sum.wheels[i].locked = lock[i].Add(def.lock, h, w.omega_radps * car.wheel_radius_m,
                                         w.hub_speed_mps, s.speed_mps);
    }
    prev_row = row;
    if (step % output_every == 0) trace->Add(row);
    if (step >= max_steps) done = true;
  }

  void Finish() {
    if (!sum.stopped) {
      sum.stopping_time_s = braking ? s.t_s - onset_t : 0.0;
      sum.stopping_distance_m = distance;
      if (trace->last_t_s() != s.t_s) trace->Add(prev_row);
    }
    sum.end_reason = EndReasonName(sum.stopped  ? EndReason::kStopped
                                   : overturned ? EndReason::kOverturned
                                                : EndReason::kMaxTime);
    // The car's slip metrics pool its wheels: RMS over all four, the worst overshoot, the last
    // wheel to settle.
    double sum_sq = 0.0, window = 0.0, cycles_per_s = 0.0, valve_switches_per_s = 0.0;
    for (int i = 0; i < kCarWheels; ++i) {
      WheelSummary& ws = sum.wheels[i];
      ws.slip_rms_error = metrics[i].rms();
      ws.brake_cycles_per_s = activity[i].cycles_per_s();
      ws.valve_switches_per_s = activity[i].valve_switches_per_s();
      cycles_per_s += ws.brake_cycles_per_s / kCarWheels;
      valve_switches_per_s += ws.valve_switches_per_s / kCarWheels;  // NaN without valves
      const long braked = step - onset_step;                         // the steps since brake onset
      ws.mean_fz_n = braked > 0 ? fz_sum[i] / static_cast<double>(braked) : s.wheels[i].fz_n;
      EndAirSpell(i);
      sum.max_air_time_s = std::max(sum.max_air_time_s, ws.air_time_s);
      sum.wheel_locked = sum.wheel_locked || ws.locked;
      sum_sq += metrics[i].sum_sq();
      window += metrics[i].window_s();
      sum.slip_overshoot_pct = std::max(sum.slip_overshoot_pct, metrics[i].overshoot_pct());
      const double settle = metrics[i].settling_time_s();
      sum.settling_time_s = i == 0 ? settle
                                   : (std::isnan(settle) || std::isnan(sum.settling_time_s)
                                          ? kNaN
                                          : std::max(sum.settling_time_s, settle));
    }
    sum.metrics_window_s = metrics[0].window_s();
    sum.brake_cycles_per_s = cycles_per_s;
    sum.valve_switches_per_s = valve_switches_per_s;
    sum.slip_rms_error = window > 0.0 ? std::sqrt(sum_sq / window) : 0.0;
    sum.heading_change_deg = (s.yaw_rad - yaw0) * kDeg;
    double x_end = s.x_m, y_end = s.y_m;
    if (sum.stopped) {  // at the interpolated stop row, the trace's last
      x_end = row[result.trace.Column("x_m")];
      y_end = row[result.trace.Column("y_m")];
      sum.heading_change_deg = row[result.trace.Column("yaw_deg")] - yaw0 * kDeg;
    }
    // To the left of the straight line the car was heading along at brake onset (docs/design.md
    // §6): the road y when the onset was at the start.
    sum.lateral_offset_m = !sum.onset.pre_braking
                               ? y_end
                               : -(x_end - onset_pose.x_m) * std::sin(onset_pose.yaw_rad) +
                                     (y_end - onset_pose.y_m) * std::cos(onset_pose.yaw_rad);
    sum.physics_steps = step;
    // A run that did not stop has no stopping distance to rate (docs/design.md §6): NaN, never a
    // ratio that would sort an overturned or unfinished run among the best stops.
    sum.distance_ratio = !sum.stopped ? kNaN
                         : sum.ideal_distance_m > 0.0
                             ? sum.stopping_distance_m / sum.ideal_distance_m
                             : 0.0;
    const CarLedger l = plant.Ledger();
    result.ledger.tire_impulse_ns = l.tire_impulse_x_ns;
    result.ledger.momentum_nsx = l.momentum_x_nsx;
    result.ledger.brake_work_j = l.brake_work_j;
    sum.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  }

  static constexpr size_t kTCol = 0;  // kBodyColumns: t_s
  static constexpr size_t kVCol = 3;  // kBodyColumns: v_mps

  CarPlant& plant;
  const std::array<ControlLoop*, kCarWheels> loops;
  const bool hydraulic = loops[0]->hydraulic() != nullptr;  // brake.type = "hydraulic"
  const CarRunDef car_run;
  const CarDef car;
  const TippingAngles tipping = TippingAnglesOf(car);  // once: three arctangents
  const CarMassProperties mp = DeriveMassProperties(car);
  const Road& road;
  const RunDef def;
  SpeedController speed;
  Driver driver;
  std::optional<Esc> esc_ctl;  // [esc] enabled
  AxleStrategy strategy{car_run.strategy};
  const double h;
  const std::chrono::steady_clock::time_point wall_start;
  const long output_every;
  const long max_steps;
  const int control_every;
  const double ts;  // the ECU's sampling period

  RunResult result;
  RunSummary& sum = result.summary;
  std::optional<CarTrace> trace;
  std::optional<EcuSensors> ecu;
  std::vector<SurfaceIdentifier> identifiers;
  std::optional<WheelLoadEstimator> wheel_loads;  // the identifiers' F̂z while braking
  // ∫Tb dt per wheel since the last control instant, the brakes' delivered torque.
  std::array<double, kCarWheels> torque_impulse_nms{};
  CarState s;
  double yaw0 = 0.0;
  std::array<double, kCarWheels> omega_true{}, omega_used{};
  double v_at_tick = 0.0;
  BodyInputs body;
  std::array<WheelInputs, kCarWheels> in{};
  std::array<BrakeMeasurement, kCarWheels> m{};
  std::vector<double> prev_row, row;
  std::array<SlipMetrics, kCarWheels> metrics;
  std::array<BrakeActivity, kCarWheels> activity;
  std::array<LockDetector, kCarWheels> lock{};
  std::array<double, kCarWheels> fz_sum{}, airborne_for{};
  bool overturned = false;
  bool in_window = true;
  // Before and at brake onset (docs/design.md §9, "Driving and steady state").
  bool braking = false;
  long onset_step = 0;
  double onset_t = 0.0;
  RoadPose onset_pose;
  std::optional<SteadyStateMonitor> monitor;
  bool steady = false;  // the monitor's verdict after the last step
  std::array<double, 2> v_road{};
  double lateral_accel_mps2 = 0.0;
  double distance = 0.0, prev_speed = 0.0;
  long step = 0;
  bool done = false;
  bool taken = false;
  std::string failure;  // what a failed step threw: the session cannot go on
};

CarBrakingSession::CarBrakingSession(CarPlant& plant,
                                     const std::array<ControlLoop*, kCarWheels>& loops,
                                     const CarRunDef& car_run, const CarDef& car, const Road& road,
                                     const RunDef& def, TraceSink* sink)
    : impl_(std::make_unique<Impl>(plant, loops, car_run, car, road, def, sink)) {}

CarBrakingSession::~CarBrakingSession() = default;

const std::array<BrakeMeasurement, kCarWheels>& CarBrakingSession::measurements() const {
  return impl_->m;
}
const CarState& CarBrakingSession::state() const { return impl_->s; }
bool CarBrakingSession::done() const { return impl_->done; }
bool CarBrakingSession::braking() const { return impl_->braking; }
const TraceTable& CarBrakingSession::trace() const { return impl_->result.trace; }

double CarBrakingSession::slip_error_sq_s() const {
  double sum_sq = 0.0;
  for (const SlipMetrics& m : impl_->metrics) sum_sq += m.sum_sq();
  return sum_sq;
}

void CarBrakingSession::Step() { StepOneControlPeriod(*impl_); }

const RunResult& CarBrakingSession::result() const { return FinishedResult(*impl_); }

RunResult CarBrakingSession::TakeResult() { return TakeFinishedResult(*impl_); }

RunResult RunCarBraking(CarPlant& plant, const std::array<ControlLoop*, kCarWheels>& loops,
                        const CarRunDef& car_run, const CarDef& car, const Road& road,
                        const RunDef& def, TraceSink* sink) {
  CarBrakingSession session(plant, loops, car_run, car, road, def, sink);
  while (!session.done()) session.Step();
  return session.TakeResult();
}

}  // namespace brakelab
