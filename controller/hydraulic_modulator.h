// The hydraulic brake of one wheel (brake.type = "hydraulic"; controller/README.md, "Hydraulic
// brakes"): the master cylinder the driver's pedal pressurises, the ABS modulator's inlet and
// outlet valves with their dead times, the low-pressure accumulator and its return pump, and the
// caliper, whose torque is the pad friction times the pressure. It advances at the physics step,
// as BrakeActuator does, and has no I/O.
//
// A controller drives it in one of two ways: with a torque demand, through the pressure
// controller built on the valves (AdvanceTorque), or with the valves themselves (AdvanceValves),
// the way a production rule-based ABS does.
#ifndef BRAKELAB_CONTROLLER_HYDRAULIC_MODULATOR_H_
#define BRAKELAB_CONTROLLER_HYDRAULIC_MODULATOR_H_

#include <vector>

#include "brakelab/controller/brake_controller.h"

namespace brakelab {

// Defaults: a mid-size passenger car's front and rear disc brakes and a Bosch-type 2/2-valve
// modulator (controller/README.md, "Hydraulic brakes", gives the sources and derivations).
struct HydraulicDef {
  double master_pressure_pa = 1.2e7;    // brake.hydraulic.master_pressure_pa: full application
  double pedal_rate_pa_per_s = 1.2e8;   // brake.hydraulic.pedal_rate_pa_per_s: 0 = a step
  double build_rate_pa_per_s = 1.5e8;   // brake.hydraulic.build_rate_pa_per_s: inlet's dp/dt cap
  double build_time_constant_s = 0.02;  // brake.hydraulic.build_time_constant_s: inlet orifice
  double dump_rate_pa_per_s = 2.5e8;    // brake.hydraulic.dump_rate_pa_per_s: outlet's cap
  double dump_time_constant_s = 0.03;   // brake.hydraulic.dump_time_constant_s: outlet orifice
  double inlet_dead_time_s = 0.003;     // brake.hydraulic.inlet_dead_time_s
  double outlet_dead_time_s = 0.003;    // brake.hydraulic.outlet_dead_time_s
  double caliper_compliance_m3_per_pa = 1.5e-13;  // brake.hydraulic.caliper_compliance_m3_per_pa
  // brake.hydraulic.rear_caliper_compliance_m3_per_pa: the rear caliper's, whose one 38 mm piston
  // has (38/57)² = 0.444 of the front's area and takes that share of its fluid per bar
  double rear_caliper_compliance_m3_per_pa = 6.67e-14;
  double accumulator_volume_m3 = 4e-6;       // brake.hydraulic.accumulator_volume_m3
  double pump_rate_m3_per_s = 3e-6;          // brake.hydraulic.pump_rate_m3_per_s
  double pad_mu = 0.4;                       // brake.hydraulic.pad_mu
  double front_caliper_factor_m3 = 6.38e-4;  // brake.hydraulic.front_caliper_factor_m3: 2 A r
  double rear_caliper_factor_m3 = 2.61e-4;   // brake.hydraulic.rear_caliper_factor_m3: 2 A r
  double pressure_band_pa = 1e5;             // brake.hydraulic.pressure_band_pa: controller's hold
};

void ValidateHydraulicDef(const HydraulicDef& def);  // throws ConfigError naming brake.hydraulic.*

class HydraulicModulator {
 public:
  // Validates `def`. `step_s` is the physics step the modulator advances by; the dead times are
  // rounded to whole steps. `rear_axle` selects the rear caliper (the car's rl, rr).
  HydraulicModulator(const HydraulicDef& def, double step_s, bool rear_axle = false);

  void Reset();  // brake onset: no pressure, valves at rest (inlet open), pedal at 0

  // One physics step with the valves commanded directly; returns the caliper torque [N·m].
  double AdvanceValves(ValveMode commanded);
  // One physics step with a torque demand: the pressure controller commands the valves so that
  // the pressure predicted one dead time ahead stays within ±pressure_band_pa of demand / gain.
  double AdvanceTorque(double demand_nm);

  double pressure_pa() const { return pressure_pa_; }
  double torque_nm() const { return gain_nm_per_pa_ * pressure_pa_; }
  double gain_nm_per_pa() const { return gain_nm_per_pa_; }
  double master_pressure_pa() const;  // at the current time
  double accumulator_m3() const { return accumulator_m3_; }
  // The valves' state now, after their dead times: kBuild (inlet open, outlet closed), kHold
  // (both closed) or kDump (outlet open).
  ValveMode valve() const;
  int inlet_delay_steps() const { return static_cast<int>(inlet_queue_.size()); }
  int outlet_delay_steps() const { return static_cast<int>(outlet_queue_.size()); }

 private:
  struct State {
    double pressure_pa = 0.0;
    double accumulator_m3 = 0.0;
  };
  // Advances `s` by one step from time t_s with the valves in the given state (the physics).
  void Step(State& s, double t_s, bool inlet_open, bool outlet_open) const;
  double MasterPressureAt(double t_s) const;
  double Commit(ValveMode commanded);  // queues the command, steps the physics

  HydraulicDef def_;
  double step_s_;
  double gain_nm_per_pa_;
  double compliance_m3_per_pa_;  // this axle's caliper's
  double pressure_pa_ = 0.0;
  double accumulator_m3_ = 0.0;
  double t_s_ = 0.0;
  bool inlet_open_ = true, outlet_open_ = false;  // effective (after the dead times)
  // Commands on their way to each valve, oldest first, as ring buffers of length = dead time.
  std::vector<char> inlet_queue_, outlet_queue_;
  size_t inlet_head_ = 0, outlet_head_ = 0;
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_HYDRAULIC_MODULATOR_H_
