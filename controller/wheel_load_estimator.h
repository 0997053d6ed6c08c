// The ECU's estimate of each wheel's normal load while the car brakes (docs/design.md §10,
// "Surface identification"): the static load plus the longitudinal load transfer of the ECU's
// own deceleration estimate, delayed by the body's pitch mode.
//
//   d̂ = Σ F̂x,i / m̂                       the tyres' summed force (each wheel's F[Tb + J ω']/R)
//   x'' = ωp² (d̂ − x) − 2 ζp ωp x'        the pitch mode: the suspension carries the transfer late
//   y = x + τc x'                         springs and dampers: k θ + c θ' ∝ x + (c/k) x'
//   F̂z,i = max(Fz,i + k_i y, f_min Fz,i)  k_i = ±(m h + 4 J/R)/(2 L): + front, − rear
//
// The surface identifier divides its friction estimate by F̂z. With the static load alone, a
// front wheel whose load grows by 60 % over the pitch's first swing reads μ̂ rising at a steady
// slip, which the fit takes for a curve past its peak, and λd falls.
#ifndef BRAKELAB_CONTROLLER_WHEEL_LOAD_ESTIMATOR_H_
#define BRAKELAB_CONTROLLER_WHEEL_LOAD_ESTIMATOR_H_

#include <cstddef>
#include <vector>

namespace brakelab {

struct WheelLoadDef {
  std::vector<double> transfer_n_per_mps2;  // k_i, the steady transfer per unit d; empty: none
  double mass_kg = 342.0;                   // m̂, the ECU's nominal mass
  double pitch_frequency_hz = 0.0;          // ωp/2π; 0: the transfer follows d̂ at once
  double pitch_damping_ratio = 0.3;         // ζp
  double damper_lead_s = 0.0;               // τc = c/k of a corner at the pitch's ω
  double min_load_fraction = 0.1;           // f_min: the floor under F̂z,i / Fz,i
};

// Throws ConfigError; `static_load_n` are the Fz,i at rest (car_def.h order).
void ValidateWheelLoadDef(const WheelLoadDef& def, const std::vector<double>& static_load_n);

class WheelLoadEstimator {
 public:
  WheelLoadEstimator(const WheelLoadDef& def, std::vector<double> static_load_n);  // validates
  void Reset();
  // One control period: `force_n` is the tyres' summed braking force F̂x (> 0 braking).
  void Advance(double force_n, double period_s);
  double load_n(int wheel) const { return load_n_.at(static_cast<std::size_t>(wheel)); }

 private:
  WheelLoadDef def_;
  std::vector<double> static_load_n_;
  double x_ = 0.0, x_rate_ = 0.0;  // the pitch mode's deceleration x [m/s²] and its rate
  std::vector<double> load_n_;
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_WHEEL_LOAD_ESTIMATOR_H_
