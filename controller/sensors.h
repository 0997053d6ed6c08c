// The ECU's sensor models (docs/design.md §10; controller/README.md, "Sensors"): what a wheel-speed
// sensor and a longitudinal accelerometer report at the control instants, from the plant's true
// signals. Deterministic: the noise comes from a seeded generator, so a run is bit-reproducible.
#ifndef BRAKELAB_CONTROLLER_SENSORS_H_
#define BRAKELAB_CONTROLLER_SENSORS_H_

#include <cstdint>
#include <random>
#include <vector>

namespace brakelab {

// Scene [sensors]. With oracle = true (the default) the controller gets the true ω and v, as in
// the paper, and every other key is ignored.
struct SensorDef {
  bool oracle = true;                   // sensors.oracle
  int wheel_teeth = 48;                 // sensors.wheel_teeth: tone-wheel teeth per revolution
  double wheel_noise_radps = 0.0;       // sensors.wheel_noise_radps: white noise σ on ω
  double wheel_resolution_radps = 0.0;  // sensors.wheel_resolution_radps: ω quantum (0: none)
  bool accelerometer = false;           // sensors.accelerometer: a longitudinal a_x sensor fitted
  double accel_noise_mps2 = 0.0;        // sensors.accel_noise_mps2: white noise σ on a_x
  double accel_bias_mps2 = 0.0;         // sensors.accel_bias_mps2: constant offset on a_x
  double accel_resolution_mps2 = 0.0;   // sensors.accel_resolution_mps2: a_x quantum (0: none)
  // sensors.accel_bias_bound_mps2: the accelerometer's offset specification β, |b̂| ≤ β
  double accel_bias_bound_mps2 = 0.5;
  // sensors.accel_calibration_s: how long the ECU averaged the accelerometer while the car
  // cruised before brake onset (free-rolling wheels at constant speed: a = 0), sampled at 1 kHz;
  // its mean is b̂ at onset. 0: no cruise, the bias unknown (|b| ≤ β) until a release measures it.
  double accel_calibration_s = 1.0;
  // The estimator's deceleration model (speed_estimator.h): its uncertainty w = u |â| + δ.
  double decel_uncertainty = 0.05;  // sensors.decel_uncertainty: u (nominal mass and inertia)
  double accel_margin_mps2 = 0.02;  // sensors.accel_margin_mps2: δ
  double max_decel_mps2 = 12.0;     // sensors.max_decel_mps2: |dv̂/dt| never exceeds it
  double max_accel_mps2 = 2.0;      // sensors.max_accel_mps2: the fastest a braked wheel lifts v̂
  // Re-anchoring by release: once the drift bound B exceeds release_error · v̂, one wheel's brake
  // is held off until its wheel has rolled unbraked for at most release_max_s (the time the brake
  // takes to let go, up to 0.2 s, on top: speed_estimator.cc), never below release_min_speed_mps,
  // and with at least release_gap_s between releases.
  double release_error = 0.05;         // sensors.release_error: ε
  double release_max_s = 0.08;         // sensors.release_max_s
  double release_min_speed_mps = 8.0;  // sensors.release_min_speed_mps
  double release_gap_s = 0.1;          // sensors.release_gap_s
  // The car's yaw-rate sensor (the ECU maps each wheel's speed to the CG with it).
  double yaw_rate_noise_radps = 0.0;  // sensors.yaw_rate_noise_radps: white noise σ
  double yaw_rate_bias_radps = 0.0;   // sensors.yaw_rate_bias_radps: constant offset
  std::int64_t seed = 1;              // sensors.seed: noise generator seed
  // sensors.observer: the ECU's ω is the tone-wheel angle observer's (wheel_observer.h) instead of
  // the period reading; sensors.observer_bandwidth_radps: its error poles ωo. The observer runs
  // either way: its tyre term is the ECU's force estimate for the speed estimator.
  bool observer = true;
  double observer_bandwidth_radps = 300.0;
  // Not keys: the ECU's nominal vehicle, which the scene fills from the vehicle and the
  // controller's nominal model.
  double wheel_radius_m = 0.33;                    // R
  double wheel_inertia_kgm2 = 0.65;                // J
  double mass_kg = 342.0;                          // m̂
  std::vector<double> normal_load_n{342.0 * 9.8};  // F̂z per wheel
  std::vector<double> wheel_x_m{0.0};              // wheel centres from the CG, x forward
  std::vector<double> wheel_y_m{0.0};              // y to the left
  // Not a key: whether the ECU may release a wheel to re-anchor v̂ (the run clears it when the
  // wheels' brakes are no ABS: BrakeController::IsAbs).
  bool re_anchor = true;
};

void ValidateSensorDef(const SensorDef& def);  // throws ConfigError naming sensors.<key>

// A standard normal deviate from a 64-bit Mersenne Twister by Box–Muller: the engine's sequence
// is fixed by the C++ standard, std::normal_distribution's is not, so traces agree across
// standard libraries.
class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) : seed_(seed), engine_(seed) {}
  void Reset() {
    engine_.seed(seed_);
    has_spare_ = false;
  }
  double Next();

 private:
  std::uint64_t seed_;
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// The seed of sensor stream `stream` from one scene seed: distinct, reproducible streams per
// sensor (wheel i: i; the accelerometer: the wheel count; the yaw-rate sensor: one more).
std::uint64_t StreamSeed(std::int64_t seed, std::uint64_t stream);

// Rounds x to the nearest multiple of `quantum` (quantum ≤ 0: x unchanged).
double Quantize(double x, double quantum);

// A tone-wheel sensor with N teeth: an edge every Δ = 2π/N of wheel angle. The ECU times the
// edges (period measurement) and at each control instant t reports
//   ω = Δ (n − 1) / (t_e,last − t_e,first)
// over the n edges since the previous report plus the last edge before it (n ≥ 2), else the
// latest edge interval's Δ / (t_e,last − t_e,prev); and never more than Δ / (t − t_e,last): a
// wheel that has shown no edge for that long turns slower (so a locking wheel reads → 0). Then
// noise and quantisation. The edge times are exact within the physics step (ω linear over it).
class WheelSpeedSensor {
 public:
  WheelSpeedSensor(const SensorDef& def, std::uint64_t stream);

  // The sensor has run at ω0 before t0 (the wheel rolled up to brake onset): an edge at t0 and
  // its predecessor Δ/ω0 before.
  void Reset(double t0_s, double omega0_radps);
  void Observe(double t_s, double omega_radps);  // every physics step, after the plant advanced
  double Read(double t_s);                       // at a control instant
  // The edge times found by the last Observe, in order (for the angle observer).
  const std::vector<double>& last_edges() const { return last_edges_; }

 private:
  void AddEdge(double t_s);
  double delta_rad_;
  double noise_radps_, resolution_radps_;
  GaussianNoise noise_;
  double t_prev_s_ = 0.0, omega_prev_radps_ = 0.0, phase_rad_ = 0.0;  // angle since last edge
  double edge_last_s_ = 0.0, edge_prev_s_ = 0.0;                      // the two most recent edges
  double window_first_s_ = 0.0;  // the last edge before the previous report
  int window_edges_ = 0;         // edges in the window, that one included
  std::vector<double> last_edges_;
};

// A longitudinal accelerometer: a_meas = a_true + bias + σ n, quantised. `a_true` is the mean
// acceleration over the control period (an anti-aliased sensor read once per period).
class Accelerometer {
 public:
  Accelerometer(const SensorDef& def, std::uint64_t stream);
  void Reset() { noise_.Reset(); }
  double Read(double true_accel_mps2);

 private:
  double bias_, sigma_, resolution_;
  GaussianNoise noise_;
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_SENSORS_H_
