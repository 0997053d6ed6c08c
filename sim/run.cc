#include "brakelab/sim/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "brakelab/common/config_error.h"
#include "brakelab/controller/speed_estimator.h"
#include "brakelab/controller/surface_identifier.h"
#include "brakelab/sim/session_step.h"
#include "brakelab/sim/slip_metrics.h"

namespace brakelab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TraceRow MakeRow(const PlantState& s, double slip_ref, double v_est, const ControllerDiagnostics& d,
                 double d_actual, const HydraulicModulator* hydraulic) {
  const bool model = d.valid && d.g != 0.0;
  TraceRow r;
  r.t_s = s.t_s;
  r.x_m = s.x_m;
  r.v_mps = s.v_mps;
  r.v_est_mps = v_est;
  r.omega_radps = s.omega_radps;
  r.slip = s.slip;
  r.slip_ref = slip_ref;
  r.slip_opt_true = s.optimal_slip;
  r.mu = s.mu;
  r.fx_n = s.fx_n;
  r.fz_n = s.fz_n;
  r.brake_torque_nm = s.brake_torque_nm;
  r.slip_rate_est = d.valid ? d.slip_rate : kNaN;
  r.theta_hat = model ? d.theta_hat : kNaN;
  r.d_hat = model ? d.d_hat : kNaN;
  r.d_actual = model ? d_actual : kNaN;
  if (hydraulic) {
    r.pressure_pa = hydraulic->pressure_pa();
    r.valve = static_cast<double>(hydraulic->valve());
  }
  return r;
}

// Linear interpolation of the physical columns; the discrete signals are taken from b.
TraceRow Lerp(const TraceRow& a, const TraceRow& b, double w) {
  auto l = [w](double p, double q) { return p + w * (q - p); };
  TraceRow r = b;
  r.t_s = l(a.t_s, b.t_s);
  r.x_m = l(a.x_m, b.x_m);
  r.v_mps = l(a.v_mps, b.v_mps);
  r.v_est_mps = l(a.v_est_mps, b.v_est_mps);
  r.omega_radps = l(a.omega_radps, b.omega_radps);
  r.slip = l(a.slip, b.slip);
  r.mu = l(a.mu, b.mu);
  r.fx_n = l(a.fx_n, b.fx_n);
  r.fz_n = l(a.fz_n, b.fz_n);
  r.pressure_pa = l(a.pressure_pa, b.pressure_pa);
  return r;
}

void RequireFiniteState(const PlantState& s, const std::string& plant) {
  const double vals[] = {s.x_m, s.v_mps, s.omega_radps, s.slip, s.fx_n, s.fz_n};
  for (double v : vals) {
    if (!std::isfinite(v)) {
      std::ostringstream os;
      os << plant << " plant state became non-finite at t = " << s.t_s << " s (x = " << s.x_m
         << ", v = " << s.v_mps << ", omega = " << s.omega_radps << ", Fz = " << s.fz_n
         << "); the physics step is likely too large for this scene";
      throw std::runtime_error(os.str());
    }
  }
}

// Run-time guards (sim/README.md, "Guards"): a state no braking run can reach fails the
// run rather than produce a wrong answer.
constexpr double kBackwardsSpinRadps = 1e-3;  // a braked wheel never turns backwards
constexpr double kEnergyRiseFraction = 1e-3;  // braking only removes energy: E ≤ E0 (1 + this)

// The run's trace rows: appended to the result's table, or handed to the caller's sink as they
// come.
class QuarterTrace {
 public:
  QuarterTrace(TraceTable& kept, TraceSink* sink, bool hydraulic)
      : kept_(kept), sink_(sink), columns_(QuarterTraceColumns(hydraulic)) {
    kept_.columns.clear();
    for (const TraceColumn& c : columns_) kept_.columns.emplace_back(c.name);
    if (sink_) sink_->Columns(kept_.columns);
  }
  void Add(const TraceRow& r) {
    last_t_s_ = r.t_s;
    double values[std::size(kTraceColumns) + std::size(kHydraulicTraceColumns)];
    for (size_t i = 0; i < columns_.size(); ++i) values[i] = r.*columns_[i].member;
    const std::span<const double> row(values, columns_.size());
    if (sink_) {
      sink_->Row(row);
    } else {
      kept_.AddRow(row);
    }
  }
  double last_t_s() const { return last_t_s_; }

 private:
  TraceTable& kept_;
  TraceSink* sink_;
  std::vector<TraceColumn> columns_;
  double last_t_s_ = kNaN;
};

[[noreturn]] void FailGuard(const std::string& plant, double t_s, const std::string& what) {
  std::ostringstream os;
  os << plant << " plant: " << what << " at t = " << t_s << " s; the result would be wrong";
  throw std::runtime_error(os.str());
}

}  // namespace

std::vector<TraceColumn> QuarterTraceColumns(bool hydraulic) {
  std::vector<TraceColumn> out(std::begin(kTraceColumns), std::end(kTraceColumns));
  if (hydraulic)
    out.insert(out.end(), std::begin(kHydraulicTraceColumns), std::end(kHydraulicTraceColumns));
  return out;
}

void ValidateLockRule(const LockRule& rule) {
  RequireNonNegative(rule.min_speed_mps, "metrics.lock_min_speed_mps");
  RequirePositive(rule.min_duration_s, "metrics.lock_min_duration_s");
}

void ValidateRunDef(const RunDef& def, double physics_step_s) {
  RequireNonNegative(def.stop_speed_mps, "sim.stop_speed_mps");
  RequirePositive(def.max_time_s, "sim.max_time_s");
  RequirePositive(def.output_period_s, "sim.output_period_s");
  ValidateSlipReferenceDef(def.reference);
  ValidateSensorDef(def.sensors);
  RequireNonNegative(def.metrics_end_speed_mps, "sim.metrics_end_speed_mps");
  ValidateLockRule(def.lock);
  RequirePositive(def.gravity_mps2, "sim.gravity_mps2");
  // Both counts below become integers in RunBraking; the bounds keep those conversions
  // defined for any finite input (a run of 1e15 steps would take years anyway).
  const double ratio = def.output_period_s / physics_step_s;
  if (!(ratio >= 1.0 - 1e-9 && ratio <= kMaxRunSteps) ||
      std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
    throw ConfigError("sim.output_period_s", "a whole multiple (>= 1) of sim.physics_step_s");
  }
  if (!(def.max_time_s / physics_step_s <= kMaxRunSteps)) {
    throw ConfigError("sim.max_time_s", "at most 1e15 physics steps (sim.physics_step_s)");
  }
}

void ValidateStepStability(double normal_load_n, double wheel_inertia_kgm2, double radius_m,
                           double slip_speed_floor_mps, const Road& road, double physics_step_s) {
  const double slope = road.SteepestInitialSlope();  // of any surface the wheel may meet
  const double k =
      normal_load_n * slope * radius_m * radius_m / (wheel_inertia_kgm2 * slip_speed_floor_mps);
  if (!(physics_step_s * k <= kExplicitStabilityLimit)) {
    std::ostringstream os;
    os << "a step of at most " << kExplicitStabilityLimit / k
       << " s: the wheel-spin/tire loop's rate Fz mu'(0) R^2/(J v_floor) is " << k
       << " 1/s and the explicit step is stable for h k <= " << kExplicitStabilityLimit
       << " (reduce sim.physics_step_s, or raise vehicle.wheel_inertia_kgm2 or "
          "tire.slip_speed_floor_mps)";
    throw ConfigError("sim.physics_step_s", os.str());
  }
}

// Everything the run keeps between physics steps: RunBraking's locals, step by step.
struct BrakingSession::Impl {
  Impl(Plant& p, ControlLoop& l, const Road& r, const RunDef& d, TraceSink* sink)
      : plant(p),
        loop(l),
        road(r),
        def(d),
        h(plant.step_s()),
        wall_start((ValidateRunDef(def, h), std::chrono::steady_clock::now())),
        output_every(std::lround(def.output_period_s / h)),
        max_steps(std::lround(std::ceil(def.max_time_s / h))),
        control_every(loop.steps_per_period()),
        ts(control_every * h) {
    sum.plant = plant.Name();
    sum.controller = loop.controller().Name();
    loop.Reset();
    s = plant.State();
    x0 = s.x_m;
    sum.ideal_distance_m =
        road.IdealStoppingDistance(x0, s.v_mps, def.stop_speed_mps, def.gravity_mps2);
    const bool hydraulic = loop.hydraulic() != nullptr;
    if (!sink) {
      result.trace.values.reserve(
          static_cast<size_t>(std::min<long>(max_steps / output_every + 2, 1 << 20)) *
          QuarterTraceColumns(hydraulic).size());
    }
    trace.emplace(result.trace, sink, hydraulic);
    // The ECU's inputs (docs/design.md §10): the true ω and v under sensors.oracle, else the
    // wheel sensor's ω and the estimator's v̂; the identifier's λ* under reference.type =
    // "identified".
    if (!def.sensors.oracle) {
      SensorDef sensors = def.sensors;
      sensors.re_anchor = loop.controller().IsAbs();
      ecu.emplace(sensors, 1, def.sensors.wheel_radius_m);
      ecu->Reset(s.t_s, std::span<const double>(&s.omega_radps, 1));
    }
    if (def.reference.type == SlipReferenceType::kIdentified) {
      identifier.emplace(def.reference.identifier, 0);
    }
    v_used = s.v_mps;
    omega_used = s.omega_radps;
    v_at_tick = s.v_mps;
    ref = EvaluateSlipReference(def.reference, s.t_s, ReferenceSlip(s));
    prev = MakeRow(s, ref.value, v_used, {}, kNaN, loop.hydraulic());
    trace->Add(prev);
    energy0_j = plant.Ledger().mechanical_energy_j;
    done = s.v_mps <= def.stop_speed_mps || max_steps <= 0;
    if (done) {
      Finish();
    } else {
      PrepareMeasurement();
    }
  }

  double ReferenceSlip(const PlantState& st) const {
    return identifier ? identifier->optimal_slip() : st.optimal_slip;
  }

  // At a control instant, before the controller computes: the ECU samples its sensors, the
  // identifier updates, and the measurement is assembled.
  void PrepareMeasurement() {
    if (ecu) {
      ecu->Sample(s.t_s, (s.v_mps - v_at_tick) / ts, 0.0, 0.0, ts);
      v_at_tick = s.v_mps;
      omega_used = ecu->omega_radps(0);
      v_used = ecu->v_mps();
      loop.Release(ecu->released_wheel() == 0, ecu->settle_time_s(0));
    } else {
      omega_used = s.omega_radps;
      v_used = s.v_mps;
    }
    if (identifier) {
      // The brake's mean torque over the period, as eq. 1 integrated over it needs.
      identifier->Update(torque_impulse_nms / ts, omega_used, v_used, ts, loop.paused());
      torque_impulse_nms = 0.0;
      ref = EvaluateSlipReference(def.reference, s.t_s, ReferenceSlip(s));
    }
    m.t_s = s.t_s;
    m.omega_radps = omega_used;
    m.v_mps = v_used;
    m.brake_torque_nm = loop.torque_nm();
    m.slip_ref = ref.value;
    m.slip_ref_rate = ref.rate;
    m.slip_ref_accel = ref.accel;
    m.held = loop.Prepare(m) ? 1.0 : 0.0;
  }

  // One physics step: measure (the loop reads `m` at its control instants only) → ControlLoop →
  // Plant, then the guards, the metrics and the trace.
  void PhysicsStep() {
    const bool control_tick = step % control_every == 0;
    const double tb = loop.Advance(m);
    const ControllerDiagnostics diag = loop.controller().Diagnostics();
    if (control_tick) {
      // Actual lumped uncertainty: true slip at the last three control instants, and the
      // controller's F θ + G u at the middle one.
      slip_hist[0] = slip_hist[1];
      slip_hist[1] = slip_hist[2];
      slip_hist[2] = s.slip;
      if (!std::isnan(slip_hist[0]) && !std::isnan(model_mid)) {
        d_actual = (slip_hist[2] - 2.0 * slip_hist[1] + slip_hist[0]) / (ts * ts) - model_mid;
      }
      model_mid = diag.valid ? diag.f * s.theta + diag.g * diag.u : kNaN;
    }
    plant.Advance(tb);
    ++step;
    s = plant.State();
    torque_impulse_nms += s.brake_torque_nm * h;  // delivered over the step
    RequireFiniteState(s, sum.plant);
    if (ecu) {
      ecu->Observe(s.t_s, std::span<const double>(&s.omega_radps, 1),
                   std::span<const double>(&tb, 1));
    }
    if (s.omega_radps < -kBackwardsSpinRadps) {
      FailGuard(
          sum.plant, s.t_s,
          "the braked wheel spins backwards (omega = " + std::to_string(s.omega_radps) + " rad/s)");
    }
    if (step % output_every == 0) {
      const double e = plant.Ledger().mechanical_energy_j;
      if (e > energy0_j * (1.0 + kEnergyRiseFraction)) {
        FailGuard(sum.plant, s.t_s,
                  "mechanical energy rose from " + std::to_string(energy0_j) + " J to " +
                      std::to_string(e) + " J with no source");
      }
    }
    ref = EvaluateSlipReference(def.reference, s.t_s, ReferenceSlip(s));
    TraceRow row = MakeRow(s, ref.value, ecu ? v_used : s.v_mps, diag, d_actual, loop.hydraulic());
    sum.peak_brake_torque_nm = std::max(sum.peak_brake_torque_nm, s.brake_torque_nm);

    if (in_window && s.v_mps >= def.metrics_end_speed_mps) {
      metrics.Add(s.t_s, h, s.slip, ref.value);
      activity.Add(h, s.brake_torque_nm, loop.valve());
    } else {
      in_window = false;
    }

    if (s.v_mps <= def.stop_speed_mps) {
      // Interpolate the crossing of the stop speed within this step.
      const double w = (prev.v_mps - def.stop_speed_mps) / (prev.v_mps - s.v_mps);
      const TraceRow stop_row = Lerp(prev, row, w);
      trace->Add(stop_row);
      sum.stopped = true;
      sum.stopping_time_s = stop_row.t_s;
      sum.stopping_distance_m = stop_row.x_m - x0;
      done = true;
      return;
    }
    sum.wheel_locked = lock.Add(def.lock, h, s.rolling_speed_mps, s.v_mps, s.v_mps);
    prev = row;
    if (step % output_every == 0) trace->Add(row);
    if (step >= max_steps) done = true;
  }

  void Finish() {
    if (!sum.stopped) {
      sum.stopping_time_s = s.t_s;
      sum.stopping_distance_m = s.x_m - x0;
      if (trace->last_t_s() != s.t_s) trace->Add(prev);
    }
    sum.end_reason = EndReasonName(sum.stopped ? EndReason::kStopped : EndReason::kMaxTime);
    metrics.Finish(sum);
    sum.brake_cycles_per_s = activity.cycles_per_s();
    sum.valve_switches_per_s = activity.valve_switches_per_s();
    sum.physics_steps = step;
    // A run that did not stop has no stopping distance to rate (docs/design.md §6): NaN, never a
    // ratio that would sort an overturned or unfinished run among the best stops.
    sum.distance_ratio = !sum.stopped ? kNaN
                         : sum.ideal_distance_m > 0.0
                             ? sum.stopping_distance_m / sum.ideal_distance_m
                             : 0.0;
    result.ledger = plant.Ledger();
    sum.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  }

  Plant& plant;
  ControlLoop& loop;
  const Road& road;
  const RunDef def;
  const double h;
  const std::chrono::steady_clock::time_point wall_start;
  const long output_every;
  const long max_steps;
  const int control_every;
  const double ts;

  RunResult result;
  RunSummary& sum = result.summary;
  std::optional<QuarterTrace> trace;
  std::optional<EcuSensors> ecu;
  std::optional<SurfaceIdentifier> identifier;
  double torque_impulse_nms = 0.0;  // ∫Tb dt since the last control instant, as delivered
  PlantState s;
  double x0 = 0.0;
  double v_used = 0.0, omega_used = 0.0;
  double v_at_tick = 0.0;  // true v at the last control instant (the accelerometer's mean)
  SlipReferenceValue ref;
  BrakeMeasurement m;
  TraceRow prev;
  LockDetector lock;
  SlipMetrics metrics;
  BrakeActivity activity;
  bool in_window = true;
  double slip_hist[3] = {kNaN, kNaN, kNaN};
  double model_mid = kNaN;
  double d_actual = kNaN;
  double energy0_j = 0.0;
  long step = 0;
  bool done = false;
  bool taken = false;
  std::string failure;  // what a failed step threw: the session cannot go on
};

BrakingSession::BrakingSession(Plant& plant, ControlLoop& loop, const Road& road, const RunDef& def,
                               TraceSink* sink)
    : impl_(std::make_unique<Impl>(plant, loop, road, def, sink)) {}

BrakingSession::~BrakingSession() = default;

const BrakeMeasurement& BrakingSession::measurement() const { return impl_->m; }
const PlantState& BrakingSession::state() const { return impl_->s; }
bool BrakingSession::done() const { return impl_->done; }
double BrakingSession::slip_error_sq_s() const { return impl_->metrics.sum_sq(); }
const TraceTable& BrakingSession::trace() const { return impl_->result.trace; }

void BrakingSession::Step() { StepOneControlPeriod(*impl_); }

const RunResult& BrakingSession::result() const { return FinishedResult(*impl_); }

RunResult BrakingSession::TakeResult() { return TakeFinishedResult(*impl_); }

RunResult RunBraking(Plant& plant, ControlLoop& loop, const Road& road, const RunDef& def,
                     TraceSink* sink) {
  BrakingSession session(plant, loop, road, def, sink);
  while (!session.done()) session.Step();
  return session.TakeResult();
}

std::optional<size_t> TraceTable::FindColumn(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) return std::nullopt;
  return static_cast<size_t>(it - columns.begin());
}

size_t TraceTable::Column(const std::string& name) const {
  if (const auto c = FindColumn(name)) return *c;
  throw std::out_of_range("no trace column '" + name + "'");
}

std::vector<double> TraceTable::ColumnValues(const std::string& name) const {
  const size_t c = Column(name);
  std::vector<double> out(rows());
  for (size_t r = 0; r < out.size(); ++r) out[r] = at(r, c);
  return out;
}

namespace {

// Where each of the quarter car's columns that `trace` has is in it.
std::vector<std::pair<double TraceRow::*, size_t>> QuarterColumnsIn(const TraceTable& trace) {
  std::vector<std::pair<double TraceRow::*, size_t>> out;
  for (const TraceColumn& c : QuarterTraceColumns(/*hydraulic=*/true)) {
    if (const auto column = trace.FindColumn(c.name)) out.emplace_back(c.member, *column);
  }
  return out;
}

TraceRow RowOf(std::span<const double> values,
               const std::vector<std::pair<double TraceRow::*, size_t>>& where) {
  TraceRow r;
  for (const auto& [member, column] : where) r.*member = values[column];
  return r;
}

}  // namespace

TraceRow QuarterRow(const TraceTable& trace, size_t row) {
  return RowOf(trace.Row(row), QuarterColumnsIn(trace));
}

std::vector<TraceRow> QuarterRows(const TraceTable& trace, size_t first_row) {
  const auto where = QuarterColumnsIn(trace);
  std::vector<TraceRow> out;
  out.reserve(trace.rows() > first_row ? trace.rows() - first_row : 0);
  for (size_t i = first_row; i < trace.rows(); ++i) out.push_back(RowOf(trace.Row(i), where));
  return out;
}

std::uint64_t HashTrace(const TraceTable& trace) {
  std::uint64_t h = 1469598103934665603ull;
  for (double v : trace.values) {
    unsigned char bytes[sizeof v];
    std::memcpy(bytes, &v, sizeof v);
    for (unsigned char b : bytes) {
      h ^= b;
      h *= 1099511628211ull;
    }
  }
  return h;
}

}  // namespace brakelab
