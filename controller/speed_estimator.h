// Vehicle reference-speed estimator (docs/design.md §10; controller/README.md, "Speed
// estimation"): the fastest wheel's rim speed, slope-limited by the accelerometer or, without one,
// by a maximum deceleration, so it coasts through the phases where every wheel slips:
//   v_c[k] = max_i ω_i[k] R
//   with a_x:    v[k] = clamp(v_c[k], v[k−1] + Ts (a_x − δ), v[k−1] + Ts (a_x + δ))
//   without:     v[k] = clamp(v_c[k], v[k−1] − Ts a_dec,     v[k−1] + Ts a_acc)
//   v[0] = v_c[0], v ≥ 0.
// A braked wheel turns slower than the car, so v_c ≤ v and the lower slope carries the estimate:
// with an a_x bias b, |b| ≤ δ, and exact wheel speeds, v − (δ − b) t ≤ v̂ ≤ v. The wheels pull the
// estimate up (at a_x + δ) only once it has fallen below the fastest of them.
#ifndef BRAKELAB_CONTROLLER_SPEED_ESTIMATOR_H_
#define BRAKELAB_CONTROLLER_SPEED_ESTIMATOR_H_

#include <optional>
#include <span>
#include <vector>

#include "brakelab/controller/sensors.h"
#include "brakelab/controller/wheel_observer.h"

namespace brakelab {

class SpeedEstimator {
 public:
  explicit SpeedEstimator(const SensorDef& def) : def_(def) {}
  void Reset() { primed_ = false; }

  // One control period: the wheels' rim speeds ω_i R [m/s], the accelerometer's reading (if one
  // is fitted: dv/dt, < 0 braking) and the period. Returns v̂ [m/s].
  double Update(std::span<const double> rim_speeds_mps, std::optional<double> accel_mps2,
                double period_s);
  double v_mps() const { return v_; }

 private:
  SensorDef def_;
  bool primed_ = false;
  double v_ = 0.0;
};

// The ECU's speed inputs for `wheels` wheels: one WheelSpeedSensor each, the accelerometer (if
// sensors.accelerometer) and the SpeedEstimator, sampled together at the control instants.
class EcuSensors {
 public:
  // `radius_m`: the ECU's nominal rolling radius (rim speed = ω R).
  EcuSensors(const SensorDef& def, int wheels, double radius_m);
  // The true wheel speeds at brake onset (the sensors ran before it; see WheelSpeedSensor).
  void Reset(double t0_s, std::span<const double> omega0_radps);
  void Observe(double t_s, std::span<const double> omega_radps);  // every physics step
  // The same, with the brake torque each wheel's actuator held over the step: drives the angle
  // observers under sensors.observer (without it they run with Tb = 0).
  void Observe(double t_s, std::span<const double> omega_radps,
               std::span<const double> brake_torque_nm);
  // At a control instant: reads every sensor and updates v̂. `true_accel_mps2` is the vehicle's
  // mean dv/dt over the last control period (what the accelerometer senses).
  void Sample(double t_s, double true_accel_mps2, double period_s);
  double omega_radps(int wheel) const { return omega_[wheel]; }
  // ω̂' of the angle observer (sensors.observer), else 0.
  double omega_rate_radps2(int wheel) const {
    return observers_.empty() ? 0.0 : observers_[wheel].omega_rate_radps2();
  }
  double v_mps() const { return estimator_.v_mps(); }

 private:
  SensorDef def_;
  double radius_m_;
  std::vector<WheelSpeedSensor> wheels_;
  std::vector<WheelObserver> observers_;  // one per wheel under sensors.observer, else none
  Accelerometer accel_;
  SpeedEstimator estimator_;
  std::vector<double> omega_, rim_;
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_SPEED_ESTIMATOR_H_
