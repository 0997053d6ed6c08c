// Electronic stability control (docs/design.md §11, "ESC"): a yaw-rate and sideslip controller
// that brakes individual wheels of the car. It reads only what the ECU measures: the speed
// estimate, the yaw-rate sensor, the lateral accelerometer, the steering angle and each wheel's
// slip from its wheel-speed sensor.
//
//   reference     r_ref = v δ / (L + K v²), |r_ref| ≤ 0.85 μ g / v   (linear bicycle model)
//   sideslip      β̂' = a_y/v − r + (β_m − β̂)/τ_β,  β_m = b r/v − m a a_y/(L C_r)
//   yaw moment    M = −(I_z/τ) dz(r − r_ref, r_db) + (I_z/(τ τ_β)) dz(β̂, β_max),
//                 β_max = atan(0.02 μ g),  dz(x, w) = x − clamp(x, −w, w)
//   wheel         M < 0 brakes a right wheel, M > 0 a left one: the front wheel when M opposes the
//                 yaw rate (oversteer), the rear when it adds to it (understeer), with
//                 T = |M| R / (t/2), at most max_torque_nm, fading to 0 as the wheel's slip goes
//                 from max_slip to 2 max_slip, and rate-limited at torque_rate_nmps.
// K is the understeer gradient [rad/(m/s²)], C_r the rear axle's cornering stiffness, I_z the
// yaw inertia, τ the response time; wheels are indexed fl, fr, rl, rr.
#ifndef BRAKELAB_CONTROLLER_ESC_H_
#define BRAKELAB_CONTROLLER_ESC_H_

#include <array>
#include <limits>

namespace brakelab {

inline constexpr int kEscWheels = 4;  // fl, fr, rl, rr

struct EscDef {
  bool enabled = false;                  // esc.enabled
  double response_time_s = 0.2;          // esc.response_time_s: τ
  double yaw_rate_deadband_degps = 2.0;  // esc.yaw_rate_deadband_degps: r_db
  double sideslip_time_s = 0.5;          // esc.sideslip_time_s: τ_β, also the β̂ blend
  double friction = 1.0;                 // esc.friction: μ the reference's cap assumes
  // esc.understeer_gradient_degpg: K [deg of road-wheel angle per g]; NaN (the default): the
  // linear bicycle model's m/L (b/C_f − a/C_r), never below 0 (an oversteering car is given
  // neutral steer's reference, not its own).
  double understeer_gradient_degpg = std::numeric_limits<double>::quiet_NaN();
  double max_torque_nm = 3000.0;    // esc.max_torque_nm: per wheel
  double max_slip = 0.3;            // esc.max_slip
  double torque_rate_nmps = 1.5e4;  // esc.torque_rate_nmps: the brake's build and release rate
  double min_speed_mps = 5.0;       // esc.min_speed_mps: no intervention below
};

// The ECU's nominal vehicle, from the car's definition (the scene fills it).
struct EscVehicle {
  double mass_kg = 1093.3;
  double a_m = 1.156, b_m = 1.422;  // CG to front and rear axle
  double track_m = 1.387;
  double wheel_radius_m = 0.344;
  double yaw_inertia_kgm2 = 1900.0;
  double gravity_mps2 = 9.81;
  // Each axle's cornering stiffness [N/rad] (both wheels).
  double front_cornering_stiffness_nprad = 1.5e5, rear_cornering_stiffness_nprad = 1.5e5;
};

// Throws ConfigError naming esc.<key>.
void ValidateEscDef(const EscDef& def);

// K [rad/(m/s²)] as EscDef says: the key, or the bicycle model's, at least 0.
double UndersteerGradient(const EscDef& def, const EscVehicle& v);

// The reference yaw rate of the header: v δ / (L + K v²), capped at 0.85 μ g / v.
double BicycleYawRate(const EscVehicle& v, double understeer_gradient, double friction,
                      double speed_mps, double steer_rad);

struct EscInputs {
  double speed_mps = 0.0;                 // v̂
  double yaw_rate_radps = 0.0;            // r, > 0 turning left
  double lateral_accel_mps2 = 0.0;        // a_y along the body's y, > 0 left
  double steer_rad = 0.0;                 // δ, the front road-wheel angle
  std::array<double, kEscWheels> slip{};  // each wheel's braking slip
};

struct EscOutput {
  double yaw_rate_ref_radps = 0.0;
  double sideslip_rad = 0.0;                   // β̂
  double moment_nm = 0.0;                      // M demanded (before the wheel's limits)
  std::array<double, kEscWheels> torque_nm{};  // what each wheel's brake is asked for
  bool active = false;                         // some wheel is braked
};

class Esc {
 public:
  Esc(const EscDef& def, const EscVehicle& vehicle);  // validates
  void Reset();
  // One control period of dt_s.
  const EscOutput& Compute(const EscInputs& in, double dt_s);
  const EscOutput& output() const { return out_; }
  // r_ref at speed v and steer δ (the reference line of the header).
  double ReferenceYawRate(double speed_mps, double steer_rad) const;
  double max_sideslip_rad() const;  // β_max = atan(0.02 μ g)

 private:
  EscDef def_;
  EscVehicle v_;
  double k_radpmps2_;  // the understeer gradient K [rad/(m/s²)]
  EscOutput out_;
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_ESC_H_
