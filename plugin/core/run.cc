#include "plugin/core/run.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "controller/validate.h"

namespace brakelab {
namespace {

constexpr double kLockSpeedFraction = 0.05;  // DESIGN §6: ωR < 0.05 v ...
constexpr double kLockMinDuration_s = 0.05;  // ... for more than 50 ms

TraceRow MakeRow(const PlantState& s, double slip_ref) {
  return {s.t_s,    s.x_m, s.v_mps, s.omega_radps, s.slip,
          slip_ref, s.mu,  s.fx_n,  s.fz_n,        s.brake_torque_nm};
}

TraceRow Lerp(const TraceRow& a, const TraceRow& b, double w) {
  auto l = [w](double p, double q) { return p + w * (q - p); };
  return {l(a.t_s, b.t_s),   l(a.x_m, b.x_m),  l(a.v_mps, b.v_mps), l(a.omega_radps, b.omega_radps),
          l(a.slip, b.slip), b.slip_ref,       l(a.mu, b.mu),       l(a.fx_n, b.fx_n),
          l(a.fz_n, b.fz_n), b.brake_torque_nm};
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

}  // namespace

void ValidateRunDef(const RunDef& def, double physics_step_s) {
  RequireNonNegative(def.stop_speed_mps, "sim.stop_speed_mps");
  RequirePositive(def.max_time_s, "sim.max_time_s");
  RequirePositive(def.output_period_s, "sim.output_period_s");
  RequireInRange(def.slip_ref, 0.0, 1.0, "reference.slip");
  RequirePositive(def.gravity_mps2, "sim.gravity_mps2");
  const double ratio = def.output_period_s / physics_step_s;
  if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
    throw ConfigError("sim.output_period_s", "a whole multiple (>= 1) of sim.physics_step_s");
  }
}

RunResult RunBraking(Plant& plant, ControlLoop& loop, const Road& road, const RunDef& def) {
  const double h = plant.step_s();
  ValidateRunDef(def, h);
  const auto wall_start = std::chrono::steady_clock::now();
  const long output_every = std::lround(def.output_period_s / h);
  const long max_steps = std::lround(std::ceil(def.max_time_s / h));

  RunResult result;
  RunSummary& sum = result.summary;
  sum.plant = plant.Name();
  sum.controller = loop.controller().Name();

  loop.Reset();
  PlantState s = plant.State();
  const double x0 = s.x_m;
  sum.ideal_distance_m =
      road.IdealStoppingDistance(x0, s.v_mps, def.stop_speed_mps, def.gravity_mps2);
  result.trace.reserve(static_cast<size_t>(std::min<long>(max_steps / output_every + 2, 1 << 20)));
  TraceRow prev = MakeRow(s, def.slip_ref);
  result.trace.push_back(prev);
  double locked_for_s = 0.0;

  const bool already_stopped = s.v_mps <= def.stop_speed_mps;
  long step = 0;
  while (!already_stopped && step < max_steps) {
    BrakeMeasurement m;
    m.t_s = s.t_s;
    m.omega_radps = s.omega_radps;
    m.v_mps = s.v_mps;
    const double tb = loop.Advance(m);
    plant.Advance(tb);
    ++step;
    s = plant.State();
    RequireFiniteState(s, sum.plant);
    TraceRow row = MakeRow(s, def.slip_ref);
    sum.peak_brake_torque_nm = std::max(sum.peak_brake_torque_nm, s.brake_torque_nm);

    if (s.v_mps <= def.stop_speed_mps) {
      // Interpolate the crossing of the stop speed within this step.
      const double w = (prev.v_mps - def.stop_speed_mps) / (prev.v_mps - s.v_mps);
      const TraceRow stop_row = Lerp(prev, row, w);
      result.trace.push_back(stop_row);
      sum.stopped = true;
      sum.stopping_time_s = stop_row.t_s;
      sum.stopping_distance_m = stop_row.x_m - x0;
      break;
    }
    // DESIGN §6 lock: ωR < 0.05 v sustained for more than 50 ms while above the stop speed.
    if (s.rolling_speed_mps < kLockSpeedFraction * s.v_mps) {
      locked_for_s += h;
      if (locked_for_s > kLockMinDuration_s) sum.wheel_locked = true;
    } else {
      locked_for_s = 0.0;
    }
    prev = row;
    if (step % output_every == 0) result.trace.push_back(row);
  }
  if (!sum.stopped) {
    sum.stopping_time_s = s.t_s;
    sum.stopping_distance_m = s.x_m - x0;
    if (result.trace.back().t_s != s.t_s) result.trace.push_back(prev);
  }
  sum.physics_steps = step;
  sum.distance_ratio =
      sum.ideal_distance_m > 0.0 ? sum.stopping_distance_m / sum.ideal_distance_m : 0.0;
  result.ledger = plant.Ledger();
  sum.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

std::uint64_t HashTrace(const std::vector<TraceRow>& trace) {
  std::uint64_t h = 1469598103934665603ull;
  for (const TraceRow& r : trace) {
    unsigned char bytes[sizeof(TraceRow)];
    std::memcpy(bytes, &r, sizeof(TraceRow));
    for (unsigned char b : bytes) {
      h ^= b;
      h *= 1099511628211ull;
    }
  }
  return h;
}

}  // namespace brakelab
