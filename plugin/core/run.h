// The braking run: a Plant and a ControlLoop stepped together until the stop rule fires, with the
// trace sampled at the output rate and the DESIGN §6 metrics computed from every physics step.
#ifndef BRAKELAB_PLUGIN_CORE_RUN_H_
#define BRAKELAB_PLUGIN_CORE_RUN_H_

#include <cstdint>
#include <string>
#include <vector>

#include "controller/control_loop.h"
#include "plugin/core/plant.h"
#include "plugin/tire/road.h"

namespace brakelab {

struct RunDef {
  double stop_speed_mps = 0.5;    // sim.stop_speed_mps: the run and the metric clock stop here
  double max_time_s = 30.0;       // sim.max_time_s: hard stop
  double output_period_s = 1e-3;  // sim.output_period_s: trace row spacing (whole physics steps)
  double slip_ref = 0.1;          // reference.slip: written to the trace, used by slip metrics
  double gravity_mps2 = 9.8;      // for the ideal distance
};

void ValidateRunDef(const RunDef& def, double physics_step_s);  // throws ConfigError

struct TraceRow {
  double t_s, x_m, v_mps, omega_radps, slip, slip_ref, mu, fx_n, fz_n, brake_torque_nm;
};

struct RunSummary {
  std::string plant;
  std::string controller;
  bool stopped = false;  // reached stop_speed_mps before max_time_s
  double stopping_distance_m = 0.0;
  double stopping_time_s = 0.0;
  double ideal_distance_m = 0.0;
  double distance_ratio = 0.0;
  bool wheel_locked = false;  // ωR < 0.05 v for more than 50 ms above the stop speed
  double peak_brake_torque_nm = 0.0;
  double wall_time_s = 0.0;
  long physics_steps = 0;
};

struct RunResult {
  std::vector<TraceRow> trace;
  RunSummary summary;
  PlantLedger ledger;  // at the end of the run (not interpolated)
};

// Runs to the stop rule. Throws std::runtime_error if the plant state turns non-finite.
RunResult RunBraking(Plant& plant, ControlLoop& loop, const Road& road, const RunDef& def);

// FNV-1a hash of the trace's bytes: equal hashes for bit-identical traces (determinism tests).
std::uint64_t HashTrace(const std::vector<TraceRow>& trace);

}  // namespace brakelab

#endif  // BRAKELAB_PLUGIN_CORE_RUN_H_
