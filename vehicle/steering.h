// The driver's open-loop steering input of the full vehicle: the road-wheel angle δ(t) of both
// front wheels (positive: a left turn), scene keys [steering] (scenes/README.md).
#ifndef BRAKELAB_VEHICLE_STEERING_H_
#define BRAKELAB_VEHICLE_STEERING_H_

#include <string>
#include <vector>

namespace brakelab {

enum class SteeringType { kNone, kConstant, kStep, kRamp, kSine, kSineWithDwell };

struct SteeringDef {
  SteeringType type = SteeringType::kNone;  // steering.type
  double angle_deg = 0.0;     // steering.angle_deg: road-wheel angle (amplitude for sine)
  double start_s = 0.0;       // steering.start_s: step, ramp and sine begin here
  double ramp_time_s = 1.0;   // steering.ramp_time_s: ramp from 0 to angle_deg over this time
  double frequency_hz = 0.5;  // steering.frequency_hz: sine and sine_with_dwell
  // steering.dwell_s: sine_with_dwell holds its second peak this long (FMVSS 126: 0.5 s).
  double dwell_s = 0.5;
  // steering.ratio: the steering wheel's angle per road-wheel angle. Nothing steers through it; a
  // manoeuvre specified in steering-wheel degrees (the sine with dwell's amplitudes, its 270°
  // limit) is converted to δ with it.
  double ratio = 16.0;
};

// Throws ConfigError naming the key. `sample_period_s` (> 0): δ(t) is read this often (the
// control period), and a sine must lie below its Nyquist frequency.
void ValidateSteeringDef(const SteeringDef& def, double sample_period_s = 0.0);
const std::vector<std::string>& SteeringTypeNames();  // "none", "constant", ... in enum order
std::string SteeringTypeName(SteeringType type);

// δ(t) [rad]: none 0; constant δ0 at every t; step δ0 from start_s; ramp 0 → δ0 over
// [start_s, start_s + ramp_time_s]; sine δ0 sin(2π f (t − start_s)) from start_s; sine_with_dwell
// (FMVSS 126 S7.9, docs/design.md §11, "Sine with dwell"), with τ = t − start_s and T = 1/f:
//   δ0 sin(2π f τ)              for 0 ≤ τ < 3T/4 (to the second peak, −δ0)
//   −δ0                         for 3T/4 ≤ τ < 3T/4 + dwell_s
//   δ0 sin(2π f (τ − dwell_s))  for 3T/4 + dwell_s ≤ τ < T + dwell_s (back to 0)
//   0                           after: the completion of steer.
double SteeringAngleAt(const SteeringDef& def, double t_s);

// The sine with dwell's completion of steer, start_s + 1/f + dwell_s (its beginning is start_s).
double SineWithDwellEnd(const SteeringDef& def);

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_STEERING_H_
