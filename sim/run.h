// The braking run: a Plant and a ControlLoop stepped together until the stop rule fires, with the
// trace sampled at the output rate and the docs/design.md §6 metrics computed from every physics
// step.
#ifndef BRAKELAB_SIM_RUN_H_
#define BRAKELAB_SIM_RUN_H_

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "brakelab/controller/control_loop.h"
#include "brakelab/controller/sensors.h"
#include "brakelab/controller/slip_reference.h"
#include "brakelab/tire/road.h"
#include "brakelab/vehicle/plant.h"

namespace brakelab {

// A locked wheel as the braking regulations define it (docs/design.md §6, "Lock detection"):
// ωR < 0.05 v for longer than min_duration_s while the vehicle is faster than min_speed_mps.
// FMVSS 135 (S7) allows no lockup "for more than 0.1 seconds" above 15 km/h, and UN R13-H
// (Annex 3) permits lock below 15 km/h, so those are the defaults.
struct LockRule {
  double min_speed_mps = 15.0 / 3.6;  // metrics.lock_min_speed_mps
  double min_duration_s = 0.1;        // metrics.lock_min_duration_s
};
void ValidateLockRule(const LockRule& rule);  // throws ConfigError naming metrics.<key>

// Counts one wheel's lock under a LockRule, physics step by physics step.
class LockDetector {
 public:
  static constexpr double kSpeedFraction = 0.05;  // "locked": ωR below 5 % of v
  // `rim_speed_mps` = ωR, `wheel_speed_mps` the wheel centre's ground speed, `vehicle_speed_mps`
  // the speed the rule's threshold applies to. Returns whether the wheel has counted as locked.
  bool Add(const LockRule& rule, double h, double rim_speed_mps, double wheel_speed_mps,
           double vehicle_speed_mps) {
    if (vehicle_speed_mps > rule.min_speed_mps &&
        rim_speed_mps < kSpeedFraction * wheel_speed_mps) {
      locked_for_s_ += h;
      if (locked_for_s_ > rule.min_duration_s) locked_ = true;
    } else {
      locked_for_s_ = 0.0;
    }
    return locked_;
  }
  bool locked() const { return locked_; }

 private:
  double locked_for_s_ = 0.0;
  bool locked_ = false;
};

struct RunDef {
  double stop_speed_mps = 0.5;    // sim.stop_speed_mps: the run and the metric clock stop here
  double max_time_s = 30.0;       // sim.max_time_s: hard stop
  double output_period_s = 1e-3;  // sim.output_period_s: trace row spacing (whole physics steps)
  SlipReferenceDef reference;     // [reference]: λd(t) given to the controller, slip metrics
  SensorDef sensors;              // [sensors]: oracle, or the ECU's sensor models and v estimate
  double metrics_end_speed_mps = 2.0;  // sim.metrics_end_speed_mps: end of the slip-metric window
  LockRule lock;                       // [metrics]: when a wheel counts as locked
  double gravity_mps2 = 9.8;           // for the ideal distance
};

// Largest number of physics steps a run (or one output period) may span.
inline constexpr double kMaxRunSteps = 1e15;

void ValidateRunDef(const RunDef& def, double physics_step_s);  // throws ConfigError

// The explicit step's stability limit for the wheel-spin/tire loop (sim/README.md,
// "Step stability"): linearised at zero slip, J ω' = R Fx gives the rate
//   k = Fz μ'(0) R² / (J v_floor)   [1/s]
// (the slip's denominator is held at v_floor below it, where k is largest). Both plants step
// this loop explicitly; RK4 is stable for h k ≤ 2.78 on the real axis. Refuses a step beyond it
// with ConfigError on sim.physics_step_s, naming the bound and the fix.
inline constexpr double kExplicitStabilityLimit = 2.78;
void ValidateStepStability(double normal_load_n, double wheel_inertia_kgm2, double radius_m,
                           double slip_speed_floor_mps, const Road& road, double physics_step_s);

// One trace row. v_est_mps is the speed the controller was given (the true v under
// sensors.oracle), slip_opt_true the true λ* under the wheel (slip_ref is the identified λ* under
// reference.type = "identified"). The last four columns are the controller's internal signals (NaN
// for a controller without them) and the actual lumped uncertainty (docs/design.md §3, Fig. 4):
//   d_actual = λ''_true − (F θ_true + G u), λ''_true by a central difference of the plant's slip
//   over the control period, F, G and u from the controller's nominal model.
struct TraceRow {
  double t_s = 0, x_m = 0, v_mps = 0, v_est_mps = 0, omega_radps = 0, slip = 0, slip_ref = 0,
         slip_opt_true = 0, mu = 0, fx_n = 0, fz_n = 0, brake_torque_nm = 0;
  double slip_rate_est = 0, theta_hat = 0, d_hat = 0, d_actual = 0;
  // A hydraulic brake's caliper pressure and valve state (ValveMode: 1 build, 0 hold, −1 dump);
  // 0 on a torque brake, whose trace has no such columns.
  double pressure_pa = 0, valve = 0;
};

// The trace's columns, in file order: the one list both the CSV header and its rows come from.
struct TraceColumn {
  const char* name;
  double TraceRow::*member;
};
inline constexpr TraceColumn kTraceColumns[] = {
    {"t_s", &TraceRow::t_s},
    {"x_m", &TraceRow::x_m},
    {"v_mps", &TraceRow::v_mps},
    {"v_est_mps", &TraceRow::v_est_mps},
    {"omega_radps", &TraceRow::omega_radps},
    {"slip", &TraceRow::slip},
    {"slip_ref", &TraceRow::slip_ref},
    {"slip_opt_true", &TraceRow::slip_opt_true},
    {"mu", &TraceRow::mu},
    {"fx_n", &TraceRow::fx_n},
    {"fz_n", &TraceRow::fz_n},
    {"brake_torque_nm", &TraceRow::brake_torque_nm},
    {"slip_rate_est", &TraceRow::slip_rate_est},
    {"theta_hat", &TraceRow::theta_hat},
    {"d_hat", &TraceRow::d_hat},
    {"d_actual", &TraceRow::d_actual},
};
// Appended to kTraceColumns under brake.type = "hydraulic" (controller/README.md, "Hydraulic
// brakes"): a torque brake's trace keeps its columns.
inline constexpr TraceColumn kHydraulicTraceColumns[] = {
    {"pressure_pa", &TraceRow::pressure_pa},
    {"valve", &TraceRow::valve},
};
// The quarter car's columns in file order: kTraceColumns, then kHydraulicTraceColumns if hydraulic.
std::vector<TraceColumn> QuarterTraceColumns(bool hydraulic);

// Why a run ended (summary end_reason); the names are written once, here.
enum class EndReason { kStopped, kMaxTime, kOverturned };
inline constexpr std::string_view kEndReasonNames[] = {"stopped", "max_time", "overturned"};
constexpr std::string_view EndReasonName(EndReason r) {
  return kEndReasonNames[static_cast<int>(r)];
}

// A wheel is in the air while its Fz is exactly 0; spells shorter than this are not counted (a
// tire spring's single-step release at a load peak is not a lift-off).
inline constexpr double kAirMinDuration_s = 0.005;

// One wheel's record in a car run's summary (summary.json "wheels"; sim/metrics.h).
struct WheelSummary {
  std::string name;             // fl, fr, rl, rr
  bool locked = false;          // ωR < 0.05 v_hub for more than 50 ms above the stop speed
  double slip_rms_error = 0.0;  // RMS of κ − λd over the active window
  double peak_brake_torque_nm = 0.0;
  double mean_fz_n = 0.0;           // mean normal load over the run
  double air_time_s = 0.0;          // time with Fz = 0, in spells of at least kAirMinDuration_s
  double brake_cycles_per_s = 0.0;  // BrakeActivity (slip_metrics.h)
  double valve_switches_per_s = std::numeric_limits<double>::quiet_NaN();  // NaN: no valves
};

struct RunSummary {
  std::string plant;
  std::string controller;
  bool stopped = false;    // reached stop_speed_mps before max_time_s
  std::string end_reason;  // EndReasonName: stopped, max_time or overturned
  double stopping_distance_m = 0.0;
  double stopping_time_s = 0.0;
  double ideal_distance_m = 0.0;
  double distance_ratio = 0.0;
  bool wheel_locked = false;  // LockRule: ωR < 0.05 v for > 0.1 s above 15 km/h
  double peak_brake_torque_nm = 0.0;
  // Slip tracking over the active window: brake onset until v < metrics_end_speed_mps.
  double slip_rms_error = 0.0;      // RMS of λ − λd
  double slip_overshoot_pct = 0.0;  // max(λ − λd) / λd · 100, 0 if λ never passes λd
  double settling_time_s = 0.0;  // from which |λ − λd| ≤ 5 % λd to the window's end; NaN if never
  double metrics_window_s = 0.0;  // length of the active window
  // BrakeActivity (slip_metrics.h) over the active window; the car: the mean of its wheels'.
  double brake_cycles_per_s = 0.0;
  double valve_switches_per_s = std::numeric_limits<double>::quiet_NaN();  // NaN: no valves
  double wall_time_s = 0.0;
  long physics_steps = 0;
  // Controller commands that were not a brake torque and were replaced by the previous one (a C
  // plug-in's NaN, ±inf, negative or above brake.max_torque_nm; every wheel's on the car).
  long rejected_controller_outputs = 0;
  // The full vehicle (vehicle.type = "car"); not reported for the quarter car.
  double heading_change_deg = 0.0;   // ψ at the stop − ψ at the start
  double max_yaw_rate_degps = 0.0;   // largest |r| during the run
  double lateral_offset_m = 0.0;     // road y of the CG at the stop (> 0: drifted left)
  double max_pitch_deg = 0.0;        // largest |pitch| during the run
  double max_roll_deg = 0.0;         // largest |roll| during the run
  double max_air_time_s = 0.0;       // the longest WheelSummary::air_time_s of the four
  std::vector<WheelSummary> wheels;  // empty for the quarter car
  // The car's pre-braking phase (brake.start_s, brake.start_condition; docs/design.md §9,
  // "Driving and steady state"), summary.json "brake_onset" when it had one. Every metric above
  // counts from the onset. The speed, lateral acceleration and drive torque are those of the
  // last step before it; x, y and yaw the pose at it.
  struct BrakeOnset {
    bool pre_braking = false;  // the run had a phase before the brakes came on
    bool reached = false;      // the brakes came on before sim.max_time_s
    double t_s = 0.0, speed_mps = 0.0, lateral_accel_mps2 = 0.0, drive_torque_nm = 0.0;
    double x_m = 0.0, y_m = 0.0, yaw_deg = 0.0;
  } onset;
  bool is_car() const { return !wheels.empty(); }
};

// A trace with named columns, row-major, for both vehicles: the quarter car's columns are
// QuarterTraceColumns (its one wheel's without a prefix), the car's are its body columns, then
// each wheel's prefixed with fl_, fr_, rl_, rr_ (sim/car_run.h).
struct TraceTable {
  std::vector<std::string> columns;
  std::vector<double> values;
  size_t rows() const { return columns.empty() ? 0 : values.size() / columns.size(); }
  double at(size_t row, size_t column) const { return values[row * columns.size() + column]; }
  std::span<const double> Row(size_t row) const {
    return std::span<const double>(values).subspan(row * columns.size(), columns.size());
  }
  void AddRow(std::span<const double> row) { values.insert(values.end(), row.begin(), row.end()); }
  std::optional<size_t> FindColumn(const std::string& name) const;  // nothing if absent
  size_t Column(const std::string& name) const;  // throws std::out_of_range if absent
  bool HasColumn(const std::string& name) const { return FindColumn(name).has_value(); }
  std::vector<double> ColumnValues(const std::string& name) const;
  double Last(const std::string& name) const { return at(rows() - 1, Column(name)); }
};

// The quarter car's rows of a trace as TraceRow, its columns found by name (a column the table
// lacks reads 0: the hydraulic pair on a torque brake), for code that works on the quarter car
// row by row (the renderer's lanes, the physics tests).
TraceRow QuarterRow(const TraceTable& trace, size_t row);
std::vector<TraceRow> QuarterRows(const TraceTable& trace, size_t first_row = 0);  // to the end

// Where a run's trace rows go as it produces them, for a trace too long to hold (docs/design.md
// §7): sim/ does no I/O, so the caller supplies the sink (app/output.h writes trace.csv
// through one). Rows arrive in time order, each exactly as the in-memory trace would hold it.
class TraceSink {
 public:
  virtual ~TraceSink() = default;
  // Once, before the first row: the column names in file order (kTraceColumns for the quarter
  // car, CarTraceColumns() for the car).
  virtual void Columns(const std::vector<std::string>& names) = 0;
  // Every row, its values in the columns' order. May throw: the run then fails with that error.
  virtual void Row(std::span<const double> values) = 0;
};

// A TraceSink that drops every row, for a caller that needs only the summary (a sweep's results
// row): its memory then does not grow with the trace either.
class DiscardTrace final : public TraceSink {
 public:
  void Columns(const std::vector<std::string>&) override {}
  void Row(std::span<const double>) override {}
};

struct RunResult {
  TraceTable trace;  // either vehicle's (only the columns if the rows went to a TraceSink)
  RunSummary summary;
  PlantLedger ledger;  // at the end of the run (not interpolated)
};

// The quarter car's braking run one control period at a time (sim/README.md, "The run,
// one control period at a time"), for a caller that steps it itself: RunBraking is a loop over
// Step, and the Python module's Simulation steps it with its own commands through the loop's
// controller (controller/basic_controllers.h, ExternalBrake), so both give the same numbers.
// The plant, loop and road are the caller's and must outlive the session; the session owns the
// metrics, the ECU's sensors and the trace.
class BrakingSession {
 public:
  // Validates `def` (ConfigError), resets the loop and records the first trace row (rows go to
  // `sink` if given, RunBraking's contract).
  BrakingSession(Plant& plant, ControlLoop& loop, const Road& road, const RunDef& def,
                 TraceSink* sink = nullptr);
  BrakingSession(const BrakingSession&) = delete;
  BrakingSession& operator=(const BrakingSession&) = delete;
  ~BrakingSession();

  // What the controller is given at the control instant the next Step starts with: the ECU's
  // sensors, or the true ω and v under sensors.oracle (docs/design.md §10), the reference λd,
  // and the torque the actuator delivers.
  const BrakeMeasurement& measurement() const;
  const PlantState& state() const;
  // The stop rule fired (v at sim.stop_speed_mps, or sim.max_time_s): result() is ready.
  bool done() const;
  // Advances one control period: the loop's controller computes once, at its first physics
  // step, and the plant steps loop.steps_per_period() times, fewer if the stop rule fires.
  // Throws std::logic_error once done or after a failed step; what RunBraking throws otherwise.
  void Step();
  // Σ (λ − λd)² h over the slip metrics' active window so far (docs/design.md §6): the integrand
  // of slip_rms_error, for a caller that rates each period.
  double slip_error_sq_s() const;
  // The rows so far (only the columns if a sink takes them).
  const TraceTable& trace() const;
  // Once done: the summary, the trace (unless a sink took it) and the ledger; std::logic_error
  // before.
  const RunResult& result() const;
  RunResult TakeResult();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs to the stop rule: BrakingSession stepped until done. The trace rows are kept in
// RunResult.trace, or, given a sink, handed to it and not kept (memory then stays bounded
// however long the run); the summary is the same either way, its metrics being computed from
// every physics step. Throws std::runtime_error if the plant state turns non-finite or a
// run-time guard fails.
RunResult RunBraking(Plant& plant, ControlLoop& loop, const Road& road, const RunDef& def,
                     TraceSink* sink = nullptr);

// FNV-1a hash of the trace's values' bytes: equal hashes for bit-identical traces (determinism
// tests).
std::uint64_t HashTrace(const TraceTable& trace);

}  // namespace brakelab

#endif  // BRAKELAB_SIM_RUN_H_
