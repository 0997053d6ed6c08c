#include "brakelab/controller/esc.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// The part of x outside [−w, w].
double DeadZone(double x, double w) { return x - std::clamp(x, -w, w); }

}  // namespace

void ValidateEscDef(const EscDef& d) {
  RequirePositive(d.response_time_s, "esc.response_time_s");
  RequireNonNegative(d.yaw_rate_deadband_degps, "esc.yaw_rate_deadband_degps");
  RequirePositive(d.sideslip_time_s, "esc.sideslip_time_s");
  RequireInRange(d.friction, 0.05, 2.0, "esc.friction");
  if (!std::isnan(d.understeer_gradient_degpg)) {
    RequireInRange(d.understeer_gradient_degpg, 0.0, 20.0, "esc.understeer_gradient_degpg");
  }
  RequireNonNegative(d.max_torque_nm, "esc.max_torque_nm");
  RequireInRange(d.max_slip, 0.01, 0.5, "esc.max_slip");
  RequirePositive(d.torque_rate_nmps, "esc.torque_rate_nmps");
  RequireNonNegative(d.min_speed_mps, "esc.min_speed_mps");
}

double UndersteerGradient(const EscDef& def, const EscVehicle& v) {
  if (!std::isnan(def.understeer_gradient_degpg)) {
    return def.understeer_gradient_degpg * kDegToRad / v.gravity_mps2;
  }
  const double l = v.a_m + v.b_m;
  const double k =
      v.mass_kg / l *
      (v.b_m / v.front_cornering_stiffness_nprad - v.a_m / v.rear_cornering_stiffness_nprad);
  return std::max(k, 0.0);
}

Esc::Esc(const EscDef& def, const EscVehicle& vehicle)
    : def_((ValidateEscDef(def), def)),
      v_(vehicle),
      k_radpmps2_(UndersteerGradient(def, vehicle)) {}

void Esc::Reset() { out_ = {}; }

double Esc::ReferenceYawRate(double speed_mps, double steer_rad) const {
  return BicycleYawRate(v_, k_radpmps2_, def_.friction, speed_mps, steer_rad);
}

double BicycleYawRate(const EscVehicle& v, double understeer_gradient, double friction,
                      double speed_mps, double steer_rad) {
  const double l = v.a_m + v.b_m;
  const double r = speed_mps * steer_rad / (l + understeer_gradient * speed_mps * speed_mps);
  // The tyres cannot turn the car faster than friction carries it round: a_y = v r ≤ μ g, with
  // 0.85 of it as margin.
  const double cap = 0.85 * friction * v.gravity_mps2 / std::max(speed_mps, 1e-3);
  return std::clamp(r, -cap, cap);
}

double Esc::max_sideslip_rad() const { return std::atan(0.02 * def_.friction * v_.gravity_mps2); }

const EscOutput& Esc::Compute(const EscInputs& in, double dt_s) {
  std::array<double, kEscWheels> want{};
  const double v = in.speed_mps;
  if (v > def_.min_speed_mps) {
    out_.yaw_rate_ref_radps = ReferenceYawRate(v, in.steer_rad);
    // The sideslip: the kinematic rate a_y/v − r carries the fast part, the linear rear tyre's
    // steady state β_m the slow part, blended over τ_β (the kinematic integral alone drifts with
    // any sensor offset).
    const double l = v_.a_m + v_.b_m;
    const double beta_model =
        v_.b_m * in.yaw_rate_radps / v -
        v_.mass_kg * v_.a_m * in.lateral_accel_mps2 / (l * v_.rear_cornering_stiffness_nprad);
    out_.sideslip_rad += dt_s * (in.lateral_accel_mps2 / v - in.yaw_rate_radps +
                                 (beta_model - out_.sideslip_rad) / def_.sideslip_time_s);
    const double kr = v_.yaw_inertia_kgm2 / def_.response_time_s;
    const double error = in.yaw_rate_radps - out_.yaw_rate_ref_radps;
    out_.moment_nm = -kr * DeadZone(error, def_.yaw_rate_deadband_degps * kDegToRad) +
                     kr / def_.sideslip_time_s * DeadZone(out_.sideslip_rad, max_sideslip_rad());
    const double m = out_.moment_nm;
    if (m != 0.0) {
      // M < 0 needs a braking force on the right, M > 0 on the left; the front wheel if M opposes
      // the yaw (oversteer), the rear if it adds to it (understeer).
      const bool left = m > 0.0;
      const bool front = m * in.yaw_rate_radps < 0.0;
      const int i = (front ? 0 : 2) + (left ? 0 : 1);
      const double slip_scale = std::clamp(2.0 - in.slip[i] / def_.max_slip, 0.0, 1.0);
      want[i] = std::min(std::abs(m) * v_.wheel_radius_m / (0.5 * v_.track_m), def_.max_torque_nm) *
                slip_scale;
    }
  } else {
    out_.yaw_rate_ref_radps = 0.0;
    out_.moment_nm = 0.0;
    out_.sideslip_rad = 0.0;
  }
  const double step = def_.torque_rate_nmps * dt_s;
  out_.active = false;
  for (int i = 0; i < kEscWheels; ++i) {
    out_.torque_nm[i] = std::clamp(want[i], out_.torque_nm[i] - step, out_.torque_nm[i] + step);
    out_.active = out_.active || out_.torque_nm[i] > 0.0;
  }
  return out_;
}

}  // namespace brakelab
