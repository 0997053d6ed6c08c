#include "brakelab/vehicle/body_modes.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// The fixed point ω = √(K(ω)/I) contracts fast: K changes by ~6 % between ω = 0 and the body's
// ω, so 40 iterations reach rounding.
constexpr int kFixedPointIterations = 40;

double Overshoot(double zeta) {
  if (zeta >= 1.0) return 0.0;
  return std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta));
}

SecondOrderMode MakeMode(double inertia, double stiffness, double damping) {
  SecondOrderMode m;
  m.inertia = inertia;
  m.stiffness = stiffness;
  m.damping = damping;
  const double omega = std::sqrt(stiffness / inertia);
  m.natural_frequency_hz = omega / kTwoPi;
  m.damping_ratio = damping / (2.0 * inertia * omega);
  m.overshoot = Overshoot(m.damping_ratio);
  return m;
}

// A single-DOF mode whose stiffness k_arm² Re Z(ω) − tilt and damping k_arm² Im Z(ω)/ω are the
// corners' at the mode's own frequency.
SecondOrderMode CornerMode(const CarDef& def, double inertia, double arm2, double tilt) {
  double omega = std::sqrt((arm2 * CornerImpedanceAt(def, 0.0).stiffness_npm - tilt) / inertia);
  for (int i = 0; i < kFixedPointIterations; ++i) {
    const CornerImpedance z = CornerImpedanceAt(def, omega);
    omega = std::sqrt((arm2 * z.stiffness_npm - tilt) / inertia);
  }
  const CornerImpedance z = CornerImpedanceAt(def, omega);
  return MakeMode(inertia, arm2 * z.stiffness_npm - tilt, arm2 * z.damping_nspm);
}

// Unit-step response of a mode: 1 − e^(−ζωt)(cos ω_d t + ζ/√(1 − ζ²) sin ω_d t) (ζ < 1).
double ModeStep(const SecondOrderMode& m, double t) {
  const double omega = kTwoPi * m.natural_frequency_hz, zeta = m.damping_ratio;
  if (zeta >= 1.0) {  // critically damped or more: the slower real pole dominates; no overshoot
    const double s = omega * (zeta - std::sqrt(zeta * zeta - 1.0));
    return 1.0 - std::exp(-s * t);
  }
  const double wd = omega * std::sqrt(1.0 - zeta * zeta);
  return 1.0 - std::exp(-zeta * omega * t) *
                   (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
}

}  // namespace

CornerImpedance CornerImpedanceAt(const CarDef& def, double omega_radps) {
  using C = std::complex<double>;
  const double k = def.suspension_stiffness_npm, c = def.suspension_damping_nspm;
  const double kt = def.tire_vertical_stiffness_npm, ct = def.tire_vertical_damping_nspm;
  CornerImpedance out;
  if (omega_radps == 0.0) {
    // Series springs; the series damping is the limit ω → 0 of Im Z/ω.
    out.stiffness_npm = k * kt / (k + kt);
    out.damping_nspm = (c * kt * kt + ct * k * k) / ((k + kt) * (k + kt));
    return out;
  }
  const C zs(k, omega_radps * c), zt(kt, omega_radps * ct);
  const C z = zs * zt / (zs + zt);
  out.stiffness_npm = z.real();
  out.damping_nspm = z.imag() / omega_radps;
  return out;
}

BodyModes ComputeBodyModes(const CarDef& def) {
  const CarMassProperties p = DeriveMassProperties(def);  // validates def
  const double m = def.mass_kg, mw = def.wheel_mass_kg, g = def.gravity_mps2;
  const double r = def.wheel_radius_m, j = def.wheel_inertia_kgm2, h = def.cg_height_m;
  const double l = def.wheelbase_m, t = def.track_width_m;

  BodyModes b;
  const double ms = p.chassis_mass_kg;
  b.sprung_mass_kg = ms;
  b.sprung_cg_height_m = h + p.chassis_cg_z_m;
  b.sprung_to_front_axle_m = p.a_m - p.chassis_cg_x_m;
  b.sprung_to_rear_axle_m = p.b_m + p.chassis_cg_x_m;
  const double hs = b.sprung_cg_height_m, as = b.sprung_to_front_axle_m;
  const double bs = b.sprung_to_rear_axle_m;
  const double ke = CornerImpedanceAt(def, 0.0).stiffness_npm;
  b.corner_static_stiffness_npm = ke;
  const double tilt = ms * g * (hs - r);  // G (header, point 3)
  b.pillar_tilt_stiffness_nmprad = tilt;

  // Pitch (points 2-4).
  b.pitch_moment_per_decel_kgm = m * h + kCarWheels * j / r;
  b.pitch_static_stiffness_nmprad = ke * l * l - tilt;
  b.pitch_per_decel_radpmps2 = b.pitch_moment_per_decel_kgm / b.pitch_static_stiffness_nmprad;
  const double mh = mw + j / (r * r);  // a rolling wheel's horizontal mass
  const double z_star = (ms * hs + kCarWheels * mh * r) / (ms + kCarWheels * mh);
  const double i_theta = def.pitch_inertia_kgm2 + ms * (hs - z_star) * (hs - z_star) +
                         kCarWheels * mh * (z_star - r) * (z_star - r);
  b.pitch_inertia_kgm2 = i_theta;
  const double arm2 = 2.0 * (as * as + bs * bs);
  b.pitch = CornerMode(def, i_theta, arm2, tilt);

  // Heave and pitch coupled (point 5), each mode at its own frequency. Mass-normalised
  // stiffness [[A, B], [B, D]] and damping [[Ac, Bc], [Bc, Dc]] per unit corner rate.
  const double sm = std::sqrt(ms * i_theta);
  double pitch_static_modal[2] = {0.0, 0.0};
  for (int mode = 0; mode < 2; ++mode) {
    double omega = kTwoPi * b.pitch.natural_frequency_hz;
    double lambda = 0.0, vz = 0.0, vth = 0.0;
    CornerImpedance z;
    for (int i = 0; i < kFixedPointIterations; ++i) {
      z = CornerImpedanceAt(def, omega);
      const double a_ = 4.0 * z.stiffness_npm / ms;
      const double b_ = 2.0 * z.stiffness_npm * (bs - as) / sm;
      const double d_ = (arm2 * z.stiffness_npm - tilt) / i_theta;
      const double mean = 0.5 * (a_ + d_), half = std::hypot(0.5 * (a_ - d_), b_);
      lambda = mode == 0 ? mean - half : mean + half;
      // Eigenvector of [[a, b], [b, d]] for λ: (b, λ − a), or (λ − d, b); take the better
      // conditioned one.
      double x = b_, y = lambda - a_;
      if (std::hypot(x, y) < std::hypot(lambda - d_, b_)) {
        x = lambda - d_;
        y = b_;
      }
      const double n = std::hypot(x, y);
      vz = x / n;
      vth = y / n;
      omega = std::sqrt(lambda);
    }
    const double ac = 4.0 * z.damping_nspm / ms;
    const double bc = 2.0 * z.damping_nspm * (bs - as) / sm;
    const double dc = arm2 * z.damping_nspm / i_theta;
    const double modal_c = vz * vz * ac + 2.0 * vz * vth * bc + vth * vth * dc;
    b.heave_pitch[mode] = MakeMode(1.0, lambda, modal_c);
    pitch_static_modal[mode] = vth * vth / lambda;
  }
  const double sum = pitch_static_modal[0] + pitch_static_modal[1];
  b.pitch_share = {pitch_static_modal[0] / sum, pitch_static_modal[1] / sum};
  // The step's peak: the highest of a scan over three periods of the slower mode, then refined
  // by golden section between that sample's neighbours (the response is smooth, with one maximum
  // between two samples 1/kScan of a period apart). Every scene load pays for this (the ECU's
  // model, config/scene.cc), so a fine scan alone would cost more than the run.
  const double period = 1.0 / b.heave_pitch[0].natural_frequency_hz;
  constexpr int kScan = 300;
  const auto response = [&b](double t) { return PitchStepResponseRad(b, 1.0, t); };
  double peak = 0.0, peak_t = 0.0;
  int best = 0;
  for (int i = 1; i <= kScan; ++i) {
    const double ti = 3.0 * period * i / kScan;
    const double v = response(ti);
    if (v > peak) {
      peak = v;
      peak_t = ti;
      best = i;
    }
  }
  if (best > 0) {
    const double step = 3.0 * period / kScan;
    double lo = peak_t - step, hi = std::min(peak_t + step, 3.0 * period);
    const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = hi - ratio * (hi - lo), x2 = lo + ratio * (hi - lo);
    double f1 = response(x1), f2 = response(x2);
    while (hi - lo > 1e-12 * period) {
      if (f1 < f2) {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + ratio * (hi - lo);
        f2 = response(x2);
      } else {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - ratio * (hi - lo);
        f1 = response(x1);
      }
    }
    const double t = 0.5 * (lo + hi), v = response(t);
    if (v > peak) {
      peak = v;
      peak_t = t;
    }
  }
  b.pitch_step_peak_time_s = peak_t;
  b.pitch_step_overshoot = peak / b.pitch_per_decel_radpmps2 - 1.0;

  // Roll (point 6).
  b.roll_moment_per_lateral_kgm = m * h + kCarWheels * j / r;  // with the gyroscopic term
  b.roll_static_stiffness_nmprad = ke * t * t - tilt;
  b.roll_per_lateral_radpmps2 = b.roll_moment_per_lateral_kgm / b.roll_static_stiffness_nmprad;
  const double camber = kCarWheels * 0.5 * j;  // the wheels roll with the body
  const double i_free = def.roll_inertia_kgm2 + ms * (hs - h) * (hs - h) +
                        kCarWheels * mw * (h - r) * (h - r) + camber;
  const double i_held = def.roll_inertia_kgm2 + ms * (hs - r) * (hs - r) + camber;
  b.roll = CornerMode(def, def.roll_inertia_kgm2 + camber, t * t, tilt);
  b.roll_hubs_free = CornerMode(def, i_free, t * t, tilt);
  b.roll_hubs_held = CornerMode(def, i_held, t * t, tilt);
  return b;
}

double PitchStepResponseRad(const BodyModes& b, double decel_mps2, double t_s) {
  if (t_s <= 0.0) return 0.0;
  double s = 0.0;
  for (int mode = 0; mode < 2; ++mode)
    s += b.pitch_share[mode] * ModeStep(b.heave_pitch[mode], t_s);
  return decel_mps2 * b.pitch_per_decel_radpmps2 * s;
}

namespace {

// θ = M/(k_j arm² − G) with k_j = 1/((1 − μ θ)/k + 1/k_t), μ = acceleration/g (point 7).
double SteadyWithJacking(const CarDef& def, double moment, double arm2, double tilt, double accel,
                         bool jacking) {
  const double k = def.suspension_stiffness_npm, kt = def.tire_vertical_stiffness_npm;
  const double mu = jacking ? accel / def.gravity_mps2 : 0.0;
  double angle = moment / (arm2 * k * kt / (k + kt) - tilt);
  for (int i = 0; i < kFixedPointIterations; ++i) {
    const double kj = 1.0 / ((1.0 - mu * angle) / k + 1.0 / kt);
    angle = moment / (arm2 * kj - tilt);
  }
  return angle;
}

}  // namespace

double SteadyPitchRad(const CarDef& def, const BodyModes& b, double decel_mps2,
                      bool forces_proportional_to_load) {
  // The pitch's arm²: heave settles, so the static stiffness is k L² (header, point 3).
  return SteadyWithJacking(def, b.pitch_moment_per_decel_kgm * decel_mps2,
                           def.wheelbase_m * def.wheelbase_m, b.pillar_tilt_stiffness_nmprad,
                           decel_mps2, forces_proportional_to_load);
}

double SteadyRollRad(const CarDef& def, const BodyModes& b, double lateral_mps2,
                     bool forces_proportional_to_load) {
  return SteadyWithJacking(def, b.roll_moment_per_lateral_kgm * lateral_mps2,
                           def.track_width_m * def.track_width_m, b.pillar_tilt_stiffness_nmprad,
                           lateral_mps2, forces_proportional_to_load);
}

LiftOffThresholds ComputeLiftOffThresholds(const CarDef& def, const BodyModes& b) {
  const double m = def.mass_kg, g = def.gravity_mps2, h = def.cg_height_m;
  const double a = def.cg_to_front_axle_m, t = def.track_width_m;
  const double shift = b.sprung_mass_kg * g * (b.sprung_cg_height_m - def.wheel_radius_m);
  LiftOffThresholds o;
  o.rear_decel_rigid_mps2 = m * g * a / b.pitch_moment_per_decel_kgm;
  o.rear_decel_mps2 =
      m * g * a / (b.pitch_moment_per_decel_kgm + shift * b.pitch_per_decel_radpmps2);
  o.rear_decel_dynamic_mps2 = o.rear_decel_mps2 / (1.0 + b.pitch_step_overshoot);
  o.inner_lateral_rigid_mps2 = g * t / (2.0 * h);
  o.inner_lateral_mps2 =
      m * g * 0.5 * t / (b.roll_moment_per_lateral_kgm + shift * b.roll_per_lateral_radpmps2);
  // The rigid figure is the textbook one, without the wheels' gyroscopic moment.
  // Half the transfer moment per axle moves the lighter axle's inner wheel's whole load:
  // t m g a/L for the rear (a < b), t m g b/L for the front.
  const double lighter = std::min(a, def.wheelbase_m - a);
  o.inner_first_lateral_mps2 =
      m * g * t * lighter / def.wheelbase_m /
      (b.roll_moment_per_lateral_kgm + shift * b.roll_per_lateral_radpmps2);
  o.inner_lateral_dynamic_mps2 =
      o.inner_lateral_mps2 /
      (1.0 + std::max(b.roll_hubs_held.overshoot, b.roll_hubs_free.overshoot));
  return o;
}

double PitchOverAngleRad(const CarDef& def, double mu) {
  const double a = def.cg_to_front_axle_m, h = def.cg_height_m, r = def.wheel_radius_m;
  const double big_a = a - mu * (h - r), big_b = h - r + mu * a;
  return std::acos(mu * r / std::hypot(big_a, big_b)) - std::atan2(big_b, big_a);
}

double PitchOverBodyPitchRad(const CarDef& def, double mu) {
  const BodyModes b = ComputeBodyModes(def);
  const CarMassProperties p = DeriveMassProperties(def);
  const double m = def.mass_kg, mw = def.wheel_mass_kg, g = def.gravity_mps2;
  const double r = def.wheel_radius_m, k = def.suspension_stiffness_npm;
  const double front_fz = 0.5 * m * g;
  const double sf = (front_fz - p.static_fz_n[kFrontLeft]) / k;  // front travel (compression)
  const double sr = -p.static_fz_n[kRearLeft] / k;               // rear wheel hanging
  const double hub_z = r - (front_fz - p.static_fz_n[kFrontLeft]) / def.tire_vertical_stiffness_npm;
  const double ms = b.sprung_mass_kg, as = b.sprung_to_front_axle_m, l = def.wheelbase_m;
  const double above = b.sprung_cg_height_m - r - sf;  // sprung CG above the front hub (body z)
  // x_cg − μ z_cg of the whole car at body pitch θ, x behind the front contact, z above the road;
  // body vectors (x, z) turn into the world as (x cos θ + z sin θ, −x sin θ + z cos θ).
  const auto margin = [&](double th) {
    const double c = std::cos(th), s = std::sin(th);
    const double xs = -as * c + above * s, zs = as * s + above * c;
    const double xr = -l * c + (sr - sf) * s, zr = l * s + (sr - sf) * c;
    const double x = (ms * xs + 2.0 * mw * xr) / m;  // the front wheels sit at the hub
    const double z = hub_z + (ms * zs + 2.0 * mw * zr) / m;
    return -x - mu * z;
  };
  // The margin falls monotonically with θ over a quarter turn either side: bisect.
  double lo = -0.25 * std::numbers::pi, hi = 0.25 * std::numbers::pi;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (margin(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace brakelab
