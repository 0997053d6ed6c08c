// Vehicle reference speed from the ECU's own sensors (docs/design.md §10, "Sensors and speed
// estimation"; controller/README.md, "Reference speed"). Production ABS estimates v from the wheel
// speeds; a braked wheel turns slower than the road, so its rim speed is only a lower bound, and
// v̂ must be carried through the braking by a deceleration and re-anchored when it may drift.
//
// Per control period Ts, with F̂x,i each wheel's mean tyre force over the period from the
// wheel-spin equation integrated over it, R ∫Fx dt = ∫Tb dt + J Δω (the ω terms telescope, so
// the reading's error never accumulates), k̂ the learnt scale and m̂ the ECU's nominal mass:
//   â = −k̂ Σ F̂x,i / m̂                          the ECU's own μ̂ g: the slope adapted to the road
//   w_m = u |â| + δ                             its error bound (u: nominal mass, brake gain)
//   a = (â/w_m² + (a_x − b̂)/β²) / (1/w_m² + 1/β²)   with an accelerometer (bias b̂, bound β)
//   v̂⁻ = v̂ + Ts clamp(a, −a_dec, a_dec)
// then the wheels' ground speeds v_i (rim speeds mapped to the CG by the yaw rate and steer):
//   a wheel rolling free (unbraked, its period reading no longer rising faster than the car
//   decelerates) is the ground speed: v̂ = v_i;
//   a braked wheel faster than v̂⁻ proves v̂ low: v̂ = min(v_i, v̂⁻ + Ts a_acc);
//   otherwise v̂ = v̂⁻.
// The drift bound B grows by Ts times the fused bound and resets at every anchor. Once B
// exceeds ε v̂ (ε: the slip error the ECU accepts) the ECU releases one wheel's brake (rear wheels
// first, alternating) until it rolls free (for at most release_max_s unbraked, after the time its
// brake takes to let go), takes v̂ from it, and corrects k̂ and b̂ by the error
// it found since the last anchor. So neither a wrong nominal mass nor an accelerometer bias can
// run v̂ away: their error is bounded by B ≤ ε v̂ between anchors.
#ifndef BRAKELAB_CONTROLLER_SPEED_ESTIMATOR_H_
#define BRAKELAB_CONTROLLER_SPEED_ESTIMATOR_H_

#include <optional>
#include <span>
#include <vector>

#include "brakelab/controller/sensors.h"
#include "brakelab/controller/wheel_observer.h"

namespace brakelab {

// One wheel as the speed estimator sees it at a control instant.
struct EstimatorWheel {
  double ground_speed_mps = 0.0;  // rim speed ω R mapped to the CG's longitudinal speed
  // The same from the period reading alone: a mean over past edges, which never extrapolates
  // (the observer's ω̂ runs ahead of a wheel whose brake was just let off, between edges).
  double reading_speed_mps = 0.0;
  double force_n = 0.0;          // F̂x along the car (> 0 braking)
  double brake_torque_nm = 0.0;  // the torque the ECU's brake delivers
  double normal_load_n = 0.0;    // the ECU's nominal F̂z
};

class SpeedEstimator {
 public:
  // `wheels`: how many wheels (1: the quarter car; 4: the car, car_def.h order, rear ones last).
  SpeedEstimator(const SensorDef& def, int wheels);
  void Reset();

  // One control period at t_s. `accel_mps2`: the accelerometer's reading if one is fitted (dv/dt,
  // < 0 braking). Returns v̂ [m/s].
  double Update(double t_s, std::span<const EstimatorWheel> wheels,
                std::optional<double> accel_mps2, double period_s);

  // The accelerometer's bias as a calibration before brake onset measured it: b̂, known to
  // kLearntBiasBound_mps2 from then on.
  void CalibrateBias(double bias_mps2);
  double v_mps() const { return v_; }
  double drift_bound_mps() const { return bound_; }
  double bias_estimate_mps2() const { return bias_; }
  // The wheel whose brake the ECU holds off to re-anchor v̂, or −1.
  int released_wheel() const { return released_; }
  long releases() const { return releases_; }
  // The longest a released wheel's brake may take to let go (fall below the free-rolling torque)
  // before the release ends anyway: a hydraulic caliper at full pressure (120 bar) takes about
  // 175 ms (controller/README.md, "Hydraulic brakes": the outlet's rate cap, then its τ).
  static constexpr double kMaxLetGo_s = 0.2;

 private:
  // What the free-rolling test compares a wheel's reading with.
  struct FreeTest {
    double a_pred_mps2;  // the car's predicted dv/dt (≤ 0)
    double floor_mps;    // the lowest ground speed v̂'s drift bound allows
    double v_mps;        // v̂⁻
    double fastest_mps;  // the fastest wheel's reading
  };
  // Records wheel i's reading and tells whether it rolls free (speed_estimator.cc).
  bool FreeRolling(int i, const EstimatorWheel& w, const FreeTest& test, double period_s);
  void Anchor(double t_s, double v_mps, double v_pred_mps, bool learn);
  int NextWheelToRelease();

  SensorDef def_;
  int wheels_;
  bool primed_ = false;
  double v_ = 0.0, bound_ = 0.0, bias_ = 0.0;
  bool bias_learnt_ = false, scale_learnt_ = false;
  double scale_ = 1.0;             // k̂: the deceleration model's learnt scale
  double model_change_mps_ = 0.0;  // ∫ w_m â dt since the last anchor
  double accel_bound_ = 0.0;       // the accelerometer's share of the drift bound B
  double accel_weight_ = 0.0;      // its weight w_a in the last period's fusion
  double anchor_t_s_ = 0.0;        // the last anchoring's time
  int released_ = -1;              // the wheel held off now, or −1
  double release_t_s_ = 0.0;       // when it was released
  double release_end_t_s_ = -1e9;  // when the last release ended
  int release_turn_ = 0;           // which wheel goes next
  long releases_ = 0;
  std::vector<std::vector<double>> history_;  // each wheel's recent readings (a ring)
  std::vector<double> unbraked_for_s_;
  long count_ = 0;  // periods since Reset
};

// The ECU's sensors for `wheels` wheels: one WheelSpeedSensor and one angle observer each (the
// observer gives the tyre force F̂x; under sensors.observer its ω̂ is also the ECU's ω), the
// accelerometer (if sensors.accelerometer), a yaw-rate sensor on the car, and the SpeedEstimator,
// sampled together at the control instants.
class EcuSensors {
 public:
  // `radius_m`: the ECU's nominal rolling radius (rim speed = ω R).
  EcuSensors(const SensorDef& def, int wheels, double radius_m);
  // The true wheel speeds at brake onset (the sensors ran before it; see WheelSpeedSensor).
  void Reset(double t0_s, std::span<const double> omega0_radps);
  // Every physics step, with the brake torque each wheel's actuator held over the step.
  void Observe(double t_s, std::span<const double> omega_radps,
               std::span<const double> brake_torque_nm);
  // At a control instant: reads every sensor and updates v̂. `true_accel_mps2` is the vehicle's
  // mean dv/dt over the last control period (what the accelerometer senses); `true_yaw_rate_radps`
  // what the yaw-rate sensor senses (0 on the quarter car); `steer_rad` the front road-wheel
  // angle from the steering-angle sensor.
  void Sample(double t_s, double true_accel_mps2, double true_yaw_rate_radps, double steer_rad,
              double period_s);
  double omega_radps(int wheel) const { return omega_[wheel]; }
  // ω̂' of the angle observer under sensors.observer, else 0.
  double omega_rate_radps2(int wheel) const {
    return def_.observer ? observers_[wheel].omega_rate_radps2() : 0.0;
  }
  double v_mps() const { return estimator_.v_mps(); }
  // Wheel i's own ground speed along its heading from v̂, the yaw rate and the steer angle: what
  // its slip is computed against (= v̂ on the quarter car).
  double wheel_speed_mps(int wheel) const { return wheel_v_[wheel]; }
  double yaw_rate_radps() const { return yaw_rate_; }
  int released_wheel() const { return estimator_.released_wheel(); }
  // How long a re-applied wheel's brake should hold its torque before its controller resumes:
  // kSettleEdges edge intervals at its speed, the time the angle observer needs to settle again
  // after the release's spin-up (control_loop.h, Release).
  double settle_time_s(int wheel) const;
  static constexpr double kSettleEdges = 3.0;
  const SpeedEstimator& estimator() const { return estimator_; }

 private:
  SensorDef def_;
  double radius_m_;
  std::vector<WheelSpeedSensor> wheels_;
  std::vector<WheelObserver> observers_;
  Accelerometer accel_;
  GaussianNoise yaw_noise_;
  SpeedEstimator estimator_;
  std::vector<double> omega_, wheel_v_;
  std::vector<double> reading_;         // each wheel's last period reading [rad/s]
  std::vector<double> torque_impulse_;  // ∫Tb dt since the last control instant [N·m·s]
  std::vector<double> force_;           // each wheel's last known tyre force [N]
  double observed_t_s_ = 0.0;
  std::vector<EstimatorWheel> in_;
  double yaw_rate_ = 0.0;
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_SPEED_ESTIMATOR_H_
