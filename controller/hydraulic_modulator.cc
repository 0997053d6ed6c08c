#include "brakelab/controller/hydraulic_modulator.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

constexpr double kMaxDeadTime_s = 0.1;  // a valve that switches later than this is no ABS valve
constexpr int kBothOpenSubsteps = 10;   // both valves open (a dead-time overlap): explicit parts

// Exact solution over h of the orifice with a rate cap, p' = sgn(target − p) min(r, |target − p|/τ)
// (controller/README.md, "Hydraulic brakes", eq. H2): linear at r while the orifice could pass
// more, then the first-order approach. |p'| ≤ r everywhere, so |Δp| ≤ r h.
double Approach(double p, double target, double rate, double tau, double h) {
  const double d = std::abs(target - p);
  if (d == 0.0) return p;
  const double sgn = target > p ? 1.0 : -1.0;
  const double t_linear = (d - rate * tau) / rate;  // until |target − p| = r τ
  if (t_linear >= h) return p + sgn * rate * h;
  double d1 = d, rest = h;
  if (t_linear > 0.0) {
    d1 = rate * tau;
    rest = h - t_linear;
  }
  return target - sgn * d1 * std::exp(-rest / tau);
}

double OrificeRate(double p, double target, double rate, double tau) {
  return std::clamp((target - p) / tau, -rate, rate);
}

// One step of a valve's dead-time line: `command` enters, and the command issued one dead time
// ago (the command itself with no dead time) comes out as the valve's state now.
bool Shift(std::vector<char>& queue, size_t& head, bool command) {
  if (queue.empty()) return command;
  const bool out = queue[head] != 0;
  queue[head] = command;
  head = (head + 1) % queue.size();
  return out;
}

int DelaySteps(double dead_time_s, double step_s) {
  return static_cast<int>(std::lround(dead_time_s / step_s));
}

}  // namespace

void ValidateHydraulicDef(const HydraulicDef& def) {
  const std::string k = "brake.hydraulic.";
  RequirePositive(def.master_pressure_pa, k + "master_pressure_pa");
  RequireInRange(def.master_pressure_pa, 0.0, 1e8, k + "master_pressure_pa");  // ≤ 1000 bar
  RequireNonNegative(def.pedal_rate_pa_per_s, k + "pedal_rate_pa_per_s");
  RequirePositive(def.build_rate_pa_per_s, k + "build_rate_pa_per_s");
  RequirePositive(def.build_time_constant_s, k + "build_time_constant_s");
  RequirePositive(def.dump_rate_pa_per_s, k + "dump_rate_pa_per_s");
  RequirePositive(def.dump_time_constant_s, k + "dump_time_constant_s");
  RequireInRange(def.inlet_dead_time_s, 0.0, kMaxDeadTime_s, k + "inlet_dead_time_s");
  RequireInRange(def.outlet_dead_time_s, 0.0, kMaxDeadTime_s, k + "outlet_dead_time_s");
  RequirePositive(def.caliper_compliance_m3_per_pa, k + "caliper_compliance_m3_per_pa");
  RequirePositive(def.rear_caliper_compliance_m3_per_pa, k + "rear_caliper_compliance_m3_per_pa");
  RequirePositive(def.accumulator_volume_m3, k + "accumulator_volume_m3");
  RequireNonNegative(def.pump_rate_m3_per_s, k + "pump_rate_m3_per_s");
  RequirePositive(def.pad_mu, k + "pad_mu");
  RequireInRange(def.pad_mu, 0.0, 2.0, k + "pad_mu");
  RequirePositive(def.front_caliper_factor_m3, k + "front_caliper_factor_m3");
  RequirePositive(def.rear_caliper_factor_m3, k + "rear_caliper_factor_m3");
  RequireNonNegative(def.pressure_band_pa, k + "pressure_band_pa");
  // The pressure controller holds a demand within its band of the pressure, and a controller that
  // integrates a torque rate leads the caliper by at most kMaxCommandLeadNm (brake_controller.h):
  // a band as wide in torque would hold its small rates for good.
  const double caliper_m3 = std::max(def.front_caliper_factor_m3, def.rear_caliper_factor_m3);
  if (!(def.pressure_band_pa * def.pad_mu * caliper_m3 < kMaxCommandLeadNm)) {
    throw ConfigError(k + "pressure_band_pa",
                      "a number whose torque at the larger caliper (pad_mu × caliper factor × "
                      "band) is below " +
                          std::to_string(std::lround(kMaxCommandLeadNm)) +
                          " N·m, the lead a torque command may keep on its brake");
  }
}

HydraulicModulator::HydraulicModulator(const HydraulicDef& def, double step_s, bool rear_axle)
    : def_((ValidateHydraulicDef(def), def)),
      step_s_((RequirePositive(step_s, "sim.physics_step_s"), step_s)),
      gain_nm_per_pa_(def.pad_mu *
                      (rear_axle ? def.rear_caliper_factor_m3 : def.front_caliper_factor_m3)),
      compliance_m3_per_pa_(rear_axle ? def.rear_caliper_compliance_m3_per_pa
                                      : def.caliper_compliance_m3_per_pa),
      inlet_queue_(DelaySteps(def.inlet_dead_time_s, step_s)),
      outlet_queue_(DelaySteps(def.outlet_dead_time_s, step_s)) {
  Reset();
}

void HydraulicModulator::Reset() {
  pressure_pa_ = 0.0;
  accumulator_m3_ = 0.0;
  t_s_ = 0.0;
  // At rest the inlet valve is open (normally open) and the outlet closed (normally closed).
  inlet_open_ = true;
  outlet_open_ = false;
  std::fill(inlet_queue_.begin(), inlet_queue_.end(), 1);
  std::fill(outlet_queue_.begin(), outlet_queue_.end(), 0);
  inlet_head_ = outlet_head_ = 0;
}

double HydraulicModulator::MasterPressureAt(double t_s) const {
  if (def_.pedal_rate_pa_per_s == 0.0) return def_.master_pressure_pa;
  return std::min(def_.master_pressure_pa, def_.pedal_rate_pa_per_s * std::max(t_s, 0.0));
}

double HydraulicModulator::master_pressure_pa() const { return MasterPressureAt(t_s_); }

ValveMode HydraulicModulator::valve() const {
  if (outlet_open_) return ValveMode::kDump;
  return inlet_open_ ? ValveMode::kBuild : ValveMode::kHold;
}

void HydraulicModulator::Step(State& s, double t_s, bool inlet_open, bool outlet_open) const {
  const double h = step_s_;
  // The return pump empties the low-pressure accumulator into the master cylinder's circuit.
  s.accumulator_m3 = std::max(0.0, s.accumulator_m3 - def_.pump_rate_m3_per_s * h);
  if (!inlet_open && !outlet_open) return;  // hold: the caliper is shut off, p is exactly held
  const double p_mc = MasterPressureAt(t_s + h);
  const double c = compliance_m3_per_pa_;
  if (inlet_open && !outlet_open) {
    s.pressure_pa =
        Approach(s.pressure_pa, p_mc, def_.build_rate_pa_per_s, def_.build_time_constant_s, h);
    return;
  }
  // The outlet passes fluid only while the accumulator has room for it (eq. H3).
  auto dump = [&](double p_before, double p_after) {
    const double room = def_.accumulator_volume_m3 - s.accumulator_m3;
    double dv = c * (p_before - p_after);
    if (dv > room) {
      dv = std::max(room, 0.0);
      p_after = p_before - dv / c;
    }
    s.accumulator_m3 += dv;
    return p_after;
  };
  if (!inlet_open) {
    s.pressure_pa = dump(s.pressure_pa, Approach(s.pressure_pa, 0.0, def_.dump_rate_pa_per_s,
                                                 def_.dump_time_constant_s, h));
    return;
  }
  // Both open (one valve's dead time overlapping the other's switch): the two flows add. Each is
  // bounded by its cap, so p' stays within [−dump rate, +build rate].
  const double dt = h / kBothOpenSubsteps;
  for (int i = 0; i < kBothOpenSubsteps; ++i) {
    const double p = s.pressure_pa;
    const double in = OrificeRate(p, p_mc, def_.build_rate_pa_per_s, def_.build_time_constant_s);
    const double out = OrificeRate(p, 0.0, def_.dump_rate_pa_per_s, def_.dump_time_constant_s);
    const double after_out = dump(p, std::max(0.0, p + out * dt));
    s.pressure_pa = std::max(0.0, after_out + in * dt);
  }
}

double HydraulicModulator::Commit(ValveMode commanded) {
  inlet_open_ = Shift(inlet_queue_, inlet_head_, commanded == ValveMode::kBuild);
  outlet_open_ = Shift(outlet_queue_, outlet_head_, commanded == ValveMode::kDump);
  State s{pressure_pa_, accumulator_m3_};
  Step(s, t_s_, inlet_open_, outlet_open_);
  pressure_pa_ = s.pressure_pa;
  accumulator_m3_ = s.accumulator_m3;
  t_s_ += step_s_;
  return torque_nm();
}

double HydraulicModulator::AdvanceValves(ValveMode commanded) { return Commit(commanded); }

double HydraulicModulator::AdvanceTorque(double demand_nm) {
  // A non-finite demand brakes nothing, as in BrakeActuator.
  const double demand = std::isfinite(demand_nm) ? std::max(demand_nm, 0.0) : 0.0;
  const double target_pa = demand / gain_nm_per_pa_;
  // The pressure one dead time ahead, from the commands already on their way to the valves (a
  // Smith predictor: the controller is the modulator's own and knows them exactly). A valve
  // whose queue is shorter keeps its latest command for the rest of the horizon.
  const size_t n_in = inlet_queue_.size(), n_out = outlet_queue_.size();
  const size_t horizon = std::max(n_in, n_out);
  auto queued = [](const std::vector<char>& q, size_t head, size_t k, bool now) {
    if (q.empty()) return now;
    return q[(head + std::min(k, q.size() - 1)) % q.size()] != 0;
  };
  State s{pressure_pa_, accumulator_m3_};
  for (size_t k = 0; k < horizon; ++k) {
    Step(s, t_s_ + static_cast<double>(k) * step_s_,
         queued(inlet_queue_, inlet_head_, k, inlet_open_),
         queued(outlet_queue_, outlet_head_, k, outlet_open_));
  }
  ValveMode mode = ValveMode::kHold;
  if (s.pressure_pa < target_pa - def_.pressure_band_pa) {
    mode = ValveMode::kBuild;
  } else if (s.pressure_pa > target_pa + def_.pressure_band_pa) {
    mode = ValveMode::kDump;
  }
  return Commit(mode);
}

}  // namespace brakelab
