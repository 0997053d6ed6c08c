#include "brakelab/controller/speed_estimator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

// A wheel is unbraked when its brake delivers less than 1 % of the torque its nominal load could
// carry on a μ = 1 road (F̂z R). It rolls free once, unbraked, its period reading over a window of
// kFreeWindowEdges edge intervals (at least kFreeWindow_s) fell at least as fast as the car
// decelerates less kFreeAccelTolerance_mps2: a wheel still spinning up rises at hundreds of m/s²
// (R² μ Fz / J), and one rolling free follows the car.
constexpr double kFreeTorqueFraction = 0.01;
constexpr double kFreeWindowEdges = 2.0;
constexpr double kFreeWindow_s = 0.004;
constexpr double kFreeAccelTolerance_mps2 = 2.0;
constexpr double kReadingLagEdges = 1.5;
constexpr long kHistory = 512;  // periods of reading history kept per wheel
// A wheel whose rim turns slower than 5 % of v̂ is locked (the lock metric's threshold): its
// brake holds it with an unknown torque.
constexpr double kTurningFraction = 0.05;
// The bias correction needs the error over a time long enough that v̂'s own noise (wheel-speed
// quantisation, a few cm/s) does not dominate it.
constexpr double kMinBiasLearning_s = 0.2;
constexpr double kMinBiasShare = 0.5;
// After an anchor has measured it, the bias is known to about (v noise)/(time between anchors),
// and the model's scale to about (v noise)/(the speed change between anchors).
constexpr double kLearntBiasBound_mps2 = 0.1;
constexpr double kLearntScaleUncertainty = 0.01;
constexpr double kMinScaleLearning_mps = 2.0;
// The smallest drift bound that calls a release: below it the wheel-speed reading's own
// quantisation (about 1 % of v at 48 teeth and 1 kHz) is the larger error.
constexpr double kMinReleaseBound_mps = 0.1;
// The lowest speed v̂'s drift bound allows, less the reading's quantisation (about 1 % of v at 48
// teeth and 1 kHz, twice over) and kMinReleaseBound_mps: where an unbraked wheel that no longer
// rises may be taken for the ground speed.
constexpr double kAnchorTolerance = 0.02;
// The smallest initial slope dμ/dλ of any road the ECU is built for: the Burckhardt presets give
// c1 c2 − c3 = 8.2 (dry cobblestone) to 30 (dry asphalt) at θ = 1, half that at θ = 0.5; this is
// half the lowest again, for a wheel carrying half its nominal load. An unbraked wheel slower than
// the ground by a slip λ on the curve's linear part spins up as J λ' = −(R² μ'(0) Fz / v) λ, so
// after ln(1/kAnchorTolerance) time constants τ = J v / (R² μ'(0) Fz) its reading is within
// kAnchorTolerance of the ground speed whether or not the reading showed the rise.
constexpr double kMinMuSlope = 2.0;

}  // namespace

SpeedEstimator::SpeedEstimator(const SensorDef& def, int wheels)
    : def_(def),
      wheels_(wheels),
      history_(wheels, std::vector<double>(kHistory, 0.0)),
      unbraked_for_s_(wheels, 0.0) {}

void SpeedEstimator::Reset() {
  primed_ = false;
  v_ = bound_ = bias_ = 0.0;
  bias_learnt_ = scale_learnt_ = false;
  scale_ = 1.0;
  model_change_mps_ = 0.0;
  anchor_t_s_ = 0.0;
  released_ = -1;
  release_t_s_ = 0.0;
  release_end_t_s_ = -1e9;
  release_turn_ = 0;
  releases_ = 0;
  std::fill(unbraked_for_s_.begin(), unbraked_for_s_.end(), 0.0);
  count_ = 0;
}

void SpeedEstimator::CalibrateBias(double bias_mps2) {
  bias_ = std::clamp(bias_mps2, -def_.accel_bias_bound_mps2, def_.accel_bias_bound_mps2);
  bias_learnt_ = true;
}

bool SpeedEstimator::FreeRolling(int i, const EstimatorWheel& w, const FreeTest& test,
                                 double period_s) {
  // The reading's history, newest last (a ring of kHistory periods).
  std::vector<double>& h = history_[i];
  h[static_cast<size_t>(count_ % kHistory)] = w.reading_speed_mps;
  const bool braked =
      w.brake_torque_nm > kFreeTorqueFraction * w.normal_load_n * def_.wheel_radius_m;
  unbraked_for_s_[i] = braked ? 0.0 : unbraked_for_s_[i] + period_s;
  if (braked || w.reading_speed_mps <= 0.0) return false;
  // Free: over the last few edge intervals the reading fell no slower than the car decelerates
  // (less a tolerance). A wheel spinning up after its brake let go rises at hundreds of m/s²;
  // a period reading changes only at edges, hence a window of two edge intervals.
  const double edge_s =
      def_.wheel_radius_m * 2.0 * std::numbers::pi / (def_.wheel_teeth * w.reading_speed_mps);
  const double window_s = std::max(kFreeWindow_s, kFreeWindowEdges * edge_s);
  const long n = std::lround(std::ceil(window_s / period_s));
  // The window must also start after the reading caught up with the release: a period reading
  // lags the wheel by up to 1.5 edge intervals (sensors.h), and a lagging reading still falls
  // with the braking phase while the wheel has begun to spin up.
  if (n >= kHistory || n > count_) return false;
  const double then = h[static_cast<size_t>((count_ - n) % kHistory)];
  const bool rising =
      w.reading_speed_mps - then > n * period_s * (test.a_pred_mps2 + kFreeAccelTolerance_mps2);
  const double settled_s = window_s + kReadingLagEdges * edge_s;
  if (rising || unbraked_for_s_[i] < settled_s) return false;
  // A wheel rolls free if it is near the ground speed already: at or above the lowest speed v̂'s
  // drift bound allows. One below it may not have recovered as far as its reading shows: on ice
  // a released wheel spins up at a few m/s², which a window of a few edges cannot tell from the
  // reading's steps, and its controller may brake it again halfway (a wheel seen rising and then
  // flat was once taken for the ground speed, and dropped v̂ from 19.5 to 10.6 m/s on ice).
  if (w.reading_speed_mps >= test.floor_mps) return true;
  // Unless it has been unbraked for longer than any road lets a wheel stay below the ground
  // speed (kMinMuSlope): then v̂ is what is wrong, as when the car yaws far enough that its
  // longitudinal speed falls faster than the tyre forces explain (the r vy term the model lacks)
  // or when v̂ ran high at walking pace, where the edges come tens of ms apart. It must not read
  // below another wheel, though: a braked wheel turns slower than the ground, so a free wheel
  // below the fastest one is not at the ground speed (a wheel in the air does not spin up).
  const double tau_s =
      def_.wheel_inertia_kgm2 * std::max(test.v_mps, w.reading_speed_mps) /
      (def_.wheel_radius_m * def_.wheel_radius_m * kMinMuSlope * std::max(w.normal_load_n, 1.0));
  return unbraked_for_s_[i] >= settled_s + tau_s * std::log(1.0 / kAnchorTolerance) &&
         w.reading_speed_mps >= test.fastest_mps * (1.0 - kAnchorTolerance) - kMinReleaseBound_mps;
}

void SpeedEstimator::Anchor(double t_s, double v_mps, double v_pred_mps, bool learn) {
  // The error found over the time since the last anchor is the integral of the fused
  // deceleration's error: its model share (the scale k̂: nominal mass, brake gain) and its
  // accelerometer share (the bias b̂), split in proportion to their bounds. Each is corrected by
  // the error it explains.
  const double since = t_s - anchor_t_s_;
  const double error = v_mps - v_pred_mps;
  // The bias is learnt only where the accelerometer carries at least half the bound: where its
  // weight is small (a slippery road, whose deceleration the model knows to a few hundredths of
  // a m/s²) the error says little about its bias, and a wrong b̂ would then be trusted more.
  double bias_part = bound_ > 0.0 ? accel_bound_ / bound_ : 0.0;
  if (bias_part < kMinBiasShare) bias_part = 0.0;
  if (learn && since >= kMinBiasLearning_s) {
    if (def_.accelerometer && accel_weight_ > 0.0 && bias_part > 0.0) {
      bias_ = std::clamp(bias_ - bias_part * error / (accel_weight_ * since),
                         -def_.accel_bias_bound_mps2, def_.accel_bias_bound_mps2);
      bias_learnt_ = true;
    }
    if (std::abs(model_change_mps_) > kMinScaleLearning_mps) {
      scale_ = std::clamp(scale_ + (1.0 - bias_part) * error / model_change_mps_,
                          1.0 - def_.decel_uncertainty, 1.0 + def_.decel_uncertainty);
      scale_learnt_ = true;
    }
  }
  model_change_mps_ = 0.0;
  accel_bound_ = 0.0;
  v_ = v_mps;
  bound_ = 0.0;
  anchor_t_s_ = t_s;
}

int SpeedEstimator::NextWheelToRelease() {
  // Rear wheels first, alternating (a rear brake carries the smallest share of the stop, and
  // releasing it costs no steering); the quarter car has its one wheel.
  if (wheels_ <= 1) return 0;
  const int rears[] = {wheels_ - 2, wheels_ - 1};
  return rears[release_turn_++ % 2];
}

double SpeedEstimator::Update(double t_s, std::span<const EstimatorWheel> wheels,
                              std::optional<double> accel_mps2, double period_s) {
  double fastest = 0.0, force = 0.0;
  for (const EstimatorWheel& w : wheels) {
    fastest = std::max(fastest, w.reading_speed_mps);
    force += w.force_n;
  }
  if (!primed_) {
    primed_ = true;
    v_ = fastest;
    anchor_t_s_ = t_s;
    return v_;
  }
  const double model =
      std::clamp(-scale_ * force / def_.mass_kg, -def_.max_decel_mps2, def_.max_decel_mps2);
  const double u = scale_learnt_ ? std::min(kLearntScaleUncertainty, def_.decel_uncertainty)
                                 : def_.decel_uncertainty;
  const double model_bound = u * std::abs(model) + def_.accel_margin_mps2;
  double a = model, drift = model_bound, model_weight = 1.0;
  accel_weight_ = 0.0;
  if (accel_mps2) {
    // Fused by their bounds' inverse squares: the model where the road is slippery (its error
    // scales with the deceleration), the accelerometer where its offset is the smaller error.
    const double accel_bound = bias_learnt_
                                   ? std::min(kLearntBiasBound_mps2, def_.accel_bias_bound_mps2)
                                   : def_.accel_bias_bound_mps2;
    const double wm = accel_bound * accel_bound, wa = model_bound * model_bound;
    model_weight = wm + wa > 0.0 ? wm / (wm + wa) : 0.5;
    accel_weight_ = 1.0 - model_weight;
    a = model_weight * model + accel_weight_ * (*accel_mps2 - bias_);
    drift = model_weight * model_bound + accel_weight_ * accel_bound;
    accel_bound_ += period_s * accel_weight_ * accel_bound;
  }
  model_change_mps_ += period_s * model_weight * model;
  a = std::clamp(a, -def_.max_decel_mps2, def_.max_decel_mps2);
  const double v_pred = std::max(v_ + period_s * a, 0.0);
  bound_ += period_s * drift;

  // Which wheels roll free, steadily: their period readings are the ground speed.
  double free_speed = -1.0;
  bool released_free = false;
  const double floor = v_pred - bound_ - kAnchorTolerance * v_pred - kMinReleaseBound_mps;
  for (int i = 0; i < static_cast<int>(wheels.size()); ++i) {
    // The tyres of an undriven car on a level road only ever hold it back: an a above 0 is the
    // readings' error (a period reading still falling after its brake let go makes the summed
    // force negative), and it would widen the free-rolling test's tolerance for a recovering
    // wheel. v̂ itself keeps it: clipping each period's force would bias v̂ high where the true
    // deceleration is as small as the readings' noise (ice), and the J Δω terms would no longer
    // telescope.
    const bool free = FreeRolling(i, wheels[i],
                                  {.a_pred_mps2 = std::min(a, 0.0),
                                   .floor_mps = floor,
                                   .v_mps = v_pred,
                                   .fastest_mps = fastest},
                                  period_s);
    if (free) free_speed = std::max(free_speed, wheels[i].reading_speed_mps);
    if (free && i == released_) released_free = true;
  }
  ++count_;
  // A release ends once its wheel rolls free (v̂ anchors on it) or once it has rolled unbraked
  // for release_max_s (then the wheel can only pull v̂ up: it may still be recovering, on ice or
  // in the air). The time its brake takes to let go comes on top, up to kMaxLetGo_s: a hydraulic
  // caliper's outlet empties it exponentially (τ 30 ms at the defaults), and a release that
  // ended while it still held 50 N·m never anchored, so the releases came back every
  // release_gap_s, each dumping the caliper into a low-pressure accumulator that then filled.
  const double released_s = t_s - release_t_s_;
  const bool expired =
      released_ >= 0 && ((released_s >= def_.release_max_s &&
                          unbraked_for_s_[released_] >= def_.release_max_s - 0.5 * period_s) ||
                         released_s >= def_.release_max_s + kMaxLetGo_s);
  if (released_ >= 0 && (released_free || expired)) {
    if (released_free) {
      Anchor(t_s, wheels[released_].reading_speed_mps, v_pred, true);
    } else {
      v_ = std::max(v_pred, std::min(wheels[released_].reading_speed_mps,
                                     v_pred + period_s * def_.max_accel_mps2));
    }
    released_ = -1;
    release_end_t_s_ = t_s;
    return v_;
  }
  if (free_speed >= 0.0) {
    // Any wheel rolling free (unbraked, or its controller let it go) is the ground speed.
    Anchor(t_s, free_speed, v_pred, false);
  } else if (fastest > v_pred) {
    v_ = std::min(fastest, v_pred + period_s * def_.max_accel_mps2);
  } else {
    v_ = v_pred;
  }
  if (def_.re_anchor && released_ < 0 &&
      bound_ > std::max(def_.release_error * v_, kMinReleaseBound_mps) &&
      v_ > def_.release_min_speed_mps && t_s - release_end_t_s_ >= def_.release_gap_s) {
    released_ = NextWheelToRelease();
    release_t_s_ = t_s;
    ++releases_;
  }
  return v_;
}

EcuSensors::EcuSensors(const SensorDef& def, int wheels, double radius_m)
    : def_(def),
      radius_m_(radius_m),
      accel_(def, static_cast<std::uint64_t>(wheels)),
      yaw_noise_(StreamSeed(def.seed, static_cast<std::uint64_t>(wheels) + 1)),
      estimator_(def, wheels),
      omega_(wheels, 0.0),
      wheel_v_(wheels, 0.0),
      reading_(wheels, 0.0),
      torque_impulse_(wheels, 0.0),
      force_(wheels, 0.0),
      in_(wheels) {
  ValidateSensorDef(def);
  if (static_cast<int>(def.wheel_x_m.size()) < wheels ||
      static_cast<int>(def.wheel_y_m.size()) < wheels ||
      static_cast<int>(def.normal_load_n.size()) < wheels) {
    throw ConfigError("sensors", "the ECU's nominal geometry for every wheel");
  }
  for (int i = 0; i < wheels; ++i) {
    wheels_.emplace_back(def, static_cast<std::uint64_t>(i));
    observers_.emplace_back(def.wheel_teeth, def.wheel_inertia_kgm2, def.observer_bandwidth_radps);
  }
}

void EcuSensors::Reset(double t0_s, std::span<const double> omega0_radps) {
  for (size_t i = 0; i < wheels_.size(); ++i) wheels_[i].Reset(t0_s, omega0_radps[i]);
  for (size_t i = 0; i < observers_.size(); ++i) observers_[i].Reset(t0_s, omega0_radps[i]);
  accel_.Reset();
  yaw_noise_.Reset();
  estimator_.Reset();
  if (def_.accelerometer && def_.accel_calibration_s > 0.0) {
    // The cruise before brake onset: the car at constant speed (a = 0), the accelerometer read
    // at 1 kHz; its mean is the bias to σ/√n.
    const long n = std::max(1L, std::lround(def_.accel_calibration_s * 1000.0));
    double sum = 0.0;
    for (long k = 0; k < n; ++k) sum += accel_.Read(0.0);
    estimator_.CalibrateBias(sum / static_cast<double>(n));
  }
  observed_t_s_ = t0_s;
  std::fill(torque_impulse_.begin(), torque_impulse_.end(), 0.0);
  std::fill(force_.begin(), force_.end(), 0.0);
  for (size_t i = 0; i < reading_.size(); ++i) reading_[i] = std::max(omega0_radps[i], 0.0);

  yaw_rate_ = 0.0;
}

void EcuSensors::Observe(double t_s, std::span<const double> omega_radps,
                         std::span<const double> brake_torque_nm) {
  for (size_t i = 0; i < wheels_.size(); ++i) {
    torque_impulse_[i] += brake_torque_nm[i] * (t_s - observed_t_s_);
    wheels_[i].Observe(t_s, omega_radps[i]);
    // Tb is held over the step: run the model to each edge, correct there, then on to t_s.
    WheelObserver& o = observers_[i];
    for (double edge_s : wheels_[i].last_edges()) {
      o.Propagate(edge_s, brake_torque_nm[i]);
      o.Edge(edge_s);
    }
    o.Propagate(t_s, brake_torque_nm[i]);
  }
  observed_t_s_ = t_s;
}

double EcuSensors::settle_time_s(int wheel) const {
  const double omega = std::max(reading_[wheel], 1e-3);
  return kSettleEdges * 2.0 * std::numbers::pi / (def_.wheel_teeth * omega);
}

void EcuSensors::Sample(double t_s, double true_accel_mps2, double true_yaw_rate_radps,
                        double steer_rad, double period_s) {
  yaw_rate_ = true_yaw_rate_radps + def_.yaw_rate_bias_radps;
  if (def_.yaw_rate_noise_radps > 0.0) yaw_rate_ += def_.yaw_rate_noise_radps * yaw_noise_.Next();
  const double r = yaw_rate_;
  const int n = static_cast<int>(wheels_.size());
  // The steered pair (the first two wheels on the car) shares one angle: its trig, once.
  const double steer_cos = std::cos(steer_rad), steer_sin = std::sin(steer_rad);
  auto steered = [n](int i) { return n > 1 && i < 2; };
  for (int i = 0; i < n; ++i) {
    const double reading = wheels_[i].Read(t_s);
    observers_[i].Constrain(t_s);
    omega_[i] = def_.observer ? observers_[i].omega_radps() : reading;
    // Wheel i at (x, y) from the CG, steered by δ (the front pair, the first two on the car):
    // its hub moves along its heading at (vx − r y) cos δ + (vy + r x) sin δ; with vy ≈ 0 the
    // rim speed maps to vx = (ωR − r x sin δ) / cos δ + r y.
    const double c = steered(i) ? steer_cos : 1.0, s = steered(i) ? steer_sin : 0.0;
    const double x = def_.wheel_x_m[i], y = def_.wheel_y_m[i];
    EstimatorWheel& w = in_[i];
    w.ground_speed_mps = (omega_[i] * radius_m_ - r * x * s) / c + r * y;
    w.reading_speed_mps = (reading * radius_m_ - r * x * s) / c + r * y;
    // The tyre's mean force over the period from the wheel-spin equation integrated over it,
    //   R ∫Fx dt = ∫Tb dt + J (ω_k − ω_{k−1}),
    // with the ECU's own brake torque and the period reading. Summed over periods the ω terms
    // telescope, so the reading's error never accumulates in v̂: over any span the car's
    // momentum change is the brake impulse plus J times the change of ω, to the reading's error.
    // A wheel at rest is held by its brake with whatever torque the tyre's force needs, not the
    // capacity the ECU commanded: its force is unknown then, and the last one it had stands in.
    const double impulse = torque_impulse_[i] + def_.wheel_inertia_kgm2 * (reading - reading_[i]);
    const bool turning = reading_[i] * radius_m_ > kTurningFraction * estimator_.v_mps() &&
                         reading * radius_m_ > kTurningFraction * estimator_.v_mps();
    if (turning) force_[i] = impulse / (radius_m_ * period_s);
    w.force_n = force_[i] * c;
    w.brake_torque_nm = observers_[i].brake_torque_nm();
    reading_[i] = reading;
    torque_impulse_[i] = 0.0;
    w.normal_load_n = def_.normal_load_n[i];
  }
  std::optional<double> a;
  if (def_.accelerometer) a = accel_.Read(true_accel_mps2);
  const double v = estimator_.Update(t_s, in_, a, period_s);
  for (int i = 0; i < n; ++i) {
    // The hub's speed along the wheel's heading, as a magnitude: a tone wheel reads |ω|, so a
    // wheel whose hub moves backwards (a car yawing about a point between its wheels, v̂ below
    // r y) is compared with how fast its hub moves, and a locked wheel there reads as sliding.
    const double c = steered(i) ? steer_cos : 1.0, s = steered(i) ? steer_sin : 0.0;
    wheel_v_[i] = std::abs((v - r * def_.wheel_y_m[i]) * c + r * def_.wheel_x_m[i] * s);
  }
}

}  // namespace brakelab
