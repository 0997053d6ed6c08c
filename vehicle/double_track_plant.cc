#include "brakelab/vehicle/double_track_plant.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

// The fixed point contracts by about μ h/L (longitudinal) and μ h/track (lateral) per iteration,
// ≈ 0.2 for the default car: warm-started from the previous stage it needs 0–2 iterations while
// the slips move slowly, up to ~18 while a wheel locks up (vehicle/README.md).
constexpr int kMaxLoadTransferIterations = 200;

}  // namespace

SupportLoads SupportWheelLoads(const std::array<double, kCarWheels>& fz_n) {
  // The warp w = (+1, −1, −1, +1) (fl, fr, rl, rr) changes neither ΣFz nor either moment (the
  // hubs sit at (±x_axle, ±t/2)): every load distribution that balances the body is fz + s w.
  // Every Fz ≥ 0 needs lo ≤ s ≤ hi; the s nearest 0 keeps the spring split until a wheel lifts.
  const double lo = std::max(-fz_n[kFrontLeft], -fz_n[kRearRight]);
  const double hi = std::min(fz_n[kFrontRight], fz_n[kRearLeft]);
  SupportLoads out;
  out.lost = lo > hi;
  const double s = out.lost ? 0.5 * (lo + hi) : std::clamp(0.0, lo, hi);
  for (int i = 0; i < kCarWheels; ++i) {
    const double warp = i == kFrontLeft || i == kRearRight ? 1.0 : -1.0;
    out.fz_n[i] = std::max(fz_n[i] + s * warp, 0.0);
  }
  return out;
}

DoubleTrackPlant::DoubleTrackPlant(const CarDef& def, Road road, double step_s,
                                   LoadTransferSolve solve, CarStepScheme scheme)
    : def_(def),
      mp_(DeriveMassProperties(def)),  // validates def
      road_(std::move(road)),
      h_(step_s),
      solve_(solve),
      scheme_(scheme),
      front_roll_share_(mp_.b_m / def.wheelbase_m),
      drag_factor_kgpm_(DragFactorKgpm(def)) {
  RequirePositive(step_s, "sim.physics_step_s");
  relax_.fill(SlipRelaxation(def.relaxation));
  // The sprung body (docs/design.md §9, "Body dynamics in the analytic plant"): its CG, and each
  // corner's mount relative to it; at rest each spring carries its corner's load less the wheel's
  // weight and each tire is deflected by its static load.
  sprung_mass_kg_ = mp_.chassis_mass_kg;
  sprung_cg_height_m_ = def.cg_height_m + mp_.chassis_cg_z_m;
  for (int i = 0; i < kCarWheels; ++i) {
    body_[i].x_m = mp_.hub_x_m[i] - mp_.chassis_cg_x_m;
    body_[i].y_m = mp_.hub_y_m[i];
    body_[i].preload_n = mp_.static_fz_n[i] - def.wheel_mass_kg * def.gravity_mps2;
    body_[i].static_deflection_m = mp_.static_fz_n[i] / def.tire_vertical_stiffness_npm;
  }
  y_[3] = def.initial_speed_mps;
  for (int i = 0; i < kCarWheels; ++i) y_[6 + i] = def.initial_speed_mps / def.wheel_radius_m;
  // The step controls' rates (docs/design.md §9, "Step control in the analytic car"): the steepest
  // initial slope of any surface the car may meet, and a bound on the unsprung corner's
  // eigenvalues, |λ| ≤ sqrt((k_s + k_t)/m_w) + (c_s + c_t)/m_w.
  mu_slope_max_ = road_.SteepestInitialSlope();
  const double mw = def.wheel_mass_kg;
  body_rate_max_ =
      std::sqrt((def.suspension_stiffness_npm + def.tire_vertical_stiffness_npm) / mw) +
      (def.suspension_damping_nspm + def.tire_vertical_damping_nspm) / mw;
}

DoubleTrackPlant::Eval DoubleTrackPlant::Evaluate(const Y& y, Accel guess) const {
  Eval e;
  Evaluate(y, guess, e);
  return e;
}

void DoubleTrackPlant::Evaluate(const Y& y, Accel guess, Eval& e) const {
  // Every field the callers read is written below, so `e` may hold an earlier evaluation.
  e.support_lost = false;
  const double vx = y[3], vy = y[4], r = y[5];
  // Drag in still air at the CG: it does not load the tires, so it stays out of e.accel.
  const double drag = drag_factor_kgpm_ > 0.0 ? -drag_factor_kgpm_ * std::hypot(vx, vy) : 0.0;
  e.drag_x_n = drag * vx;
  e.drag_y_n = drag * vy;
  HeadingTrig(y[2], e.cos_psi, e.sin_psi);
  const double c_psi = e.cos_psi, s_psi = e.sin_psi;
  const double radius = def_.wheel_radius_m;
  // Slip and surface do not depend on the loads: once per state.
  for (int i = 0; i < kCarWheels; ++i) {
    auto& w = e.wheels[i];
    const double xi = mp_.hub_x_m[i], yi = mp_.hub_y_m[i];
    // δ's cosine and sine once per Advance (cos 0 = 1 and sin 0 = 0 exactly at the rear).
    const bool front = IsFrontWheel(i);
    w.steer_rad = front ? steer_ : 0.0;
    w.steer_cos = front ? steer_cos_ : 1.0;
    w.steer_sin = front ? steer_sin_ : 0.0;
    // Hub velocity in the body frame (rigid body: v + r × r_i), then in the wheel's heading.
    const double hx = vx - r * yi, hy = vy + r * xi;
    const double c_d = w.steer_cos, s_d = w.steer_sin;
    w.vx_mps = c_d * hx + s_d * hy;
    w.vy_mps = -s_d * hx + c_d * hy;
    w.contact_x_m = y[0] + c_psi * xi - s_psi * yi;
    w.contact_y_m = y[1] + s_psi * xi + c_psi * yi;
    w.tire = &road_.TireAt(w.contact_x_m, w.contact_y_m);
    const double omega = std::max(y[6 + i], 0.0);
    w.omega_radps = omega;
    const double floor = def_.slip_speed_floor_mps;
    w.slip.slip_ratio = TireSlipRatio(w.vx_mps, omega * radius, relax_[i].slip_ratio(), floor);
    // The angle's cosine and sine in exact form; the angle itself only for a model that reads
    // it (State() computes it for the trace).
    const SlipAngleTrig trig =
        TireSlipAngleTrig(w.vx_mps, w.vy_mps, relax_[i].tan_slip_angle(), floor);
    w.slip.has_trig = true;
    w.slip.cos_slip_angle = trig.cos;
    w.slip.sin_slip_angle = trig.sin;
    w.slip.slip_angle_rad =
        w.tire->needs_slip_angle()
            ? TireSlipAngle(w.vx_mps, w.vy_mps, relax_[i].tan_slip_angle(), floor)
            : 0.0;
  }
  const double m = def_.mass_kg;
  // The forces at the loads fz (each ≥ 0).
  auto forces_with = [&](const std::array<double, kCarWheels>& fz) {
    // Summed in locals: the tires' virtual calls would make `e`'s sums reload and store each time.
    double fx_sum = 0.0, fy_sum = 0.0, mz_sum = 0.0;
    for (int i = 0; i < kCarWheels; ++i) {
      auto& w = e.wheels[i];
      w.slip.fz_n = fz[i];
      // The right-hand tires are the left's mirror image (tire_model.h MirroredForce).
      w.force = IsLeftWheel(i) ? w.tire->Force(w.slip) : w.tire->MirroredForce(w.slip);
      if (!IsFrontWheel(i)) w.force = ScaledForce(w.force, def_.rear_grip_scale);
      // Heading frame (−Fx, Fy) back to the body frame.
      const double c_d = w.steer_cos, s_d = w.steer_sin;
      w.fbx_n = -c_d * w.force.fx_n - s_d * w.force.fy_n;
      w.fby_n = -s_d * w.force.fx_n + c_d * w.force.fy_n;
      fx_sum += w.fbx_n;
      fy_sum += w.fby_n;
      mz_sum += mp_.hub_x_m[i] * w.fby_n - mp_.hub_y_m[i] * w.fbx_n + w.force.mz_nm;
    }
    e.fx_body_n = fx_sum;
    e.fy_body_n = fy_sum;
    e.mz_nm = mz_sum;
    e.accel = {fx_sum / m, fy_sum / m};
  };
  if (def_.load_transfer == LoadTransfer::kDynamic) {
    // The loads are the tires' springs under the body's state (see header): no loop to close.
    std::array<double, kCarWheels> fz{};
    for (int i = 0; i < kCarWheels; ++i) {
      const Body& b = body_[i];
      const double dz_w = y[kBody + 6 + i], vz_w = y[kBody + 10 + i];
      const double mount = y[kBody] - b.x_m * y[kBody + 1] + b.y_m * y[kBody + 2];
      const double mount_rate = y[kBody + 3] - b.x_m * y[kBody + 4] + b.y_m * y[kBody + 5];
      e.spring_n[i] = b.preload_n + def_.suspension_stiffness_npm * (dz_w - mount) +
                      def_.suspension_damping_nspm * (vz_w - mount_rate);
      const double deflection = b.static_deflection_m - dz_w;
      fz[i] = deflection > 0.0 ? std::max(0.0, def_.tire_vertical_stiffness_npm * deflection -
                                                   def_.tire_vertical_damping_nspm * vz_w)
                               : 0.0;
    }
    forces_with(fz);
    return;
  }
  // Quasi-static loads at acceleration a (docs/design.md §9), then the forces they give.
  const double long_per_wheel = m * def_.cg_height_m / (2.0 * def_.wheelbase_m);
  const double lat_per_axle = m * def_.cg_height_m / def_.track_width_m;
  auto forces_at = [&](const Accel& a) {
    std::array<double, kCarWheels> fz{};
    for (int i = 0; i < kCarWheels; ++i) {
      const double share = IsFrontWheel(i) ? front_roll_share_ : 1.0 - front_roll_share_;
      fz[i] = mp_.static_fz_n[i] + (IsFrontWheel(i) ? -1.0 : 1.0) * long_per_wheel * a.x +
              (IsLeftWheel(i) ? -1.0 : 1.0) * share * lat_per_axle * a.y;
    }
    const SupportLoads support = SupportWheelLoads(fz);
    e.support_lost = support.lost;
    forces_with(support.fz_n);
  };
  forces_at(guess);
  if (solve_ == LoadTransferSolve::kPreviousStep) {
    // The loads stay those of `guess`: e.accel is what the next step's loads will use.
    return;
  }
  Accel a = guess;
  for (int it = 0; it < kMaxLoadTransferIterations; ++it) {
    const Accel next = e.accel;
    const double change = std::hypot(next.x - a.x, next.y - a.y);
    if (change <= kLoadTransferTolMps2) return;
    a = next;
    forces_at(a);
  }
  // Past the support's edge the map has no fixed point (the moments it asks for cannot be carried
  // on the wheels): that is the state to report, not a numerical failure.
  if (e.support_lost) return;
  throw std::runtime_error(
      "double-track plant: the quasi-static load transfer did not converge in " +
      std::to_string(kMaxLoadTransferIterations) + " iterations at t = " + std::to_string(t_) +
      " s (vehicle.cg_height_m too high for the track and wheelbase?)");
}

DoubleTrackPlant::Y DoubleTrackPlant::Derivative(const Eval& e, const Y& y, double t_s) const {
  const double vx = y[3], vy = y[4], r = y[5];
  const double c_psi = e.cos_psi, s_psi = e.sin_psi;  // Evaluate's, of the same y
  const double m = def_.mass_kg;
  Y d{};
  d[0] = vx * c_psi - vy * s_psi;
  d[1] = vx * s_psi + vy * c_psi;
  d[2] = r;
  d[3] = e.fx_body_n / m + r * vy + e.drag_x_n / m;
  d[4] = e.fy_body_n / m - r * vx + e.drag_y_n / m;
  d[5] = e.mz_nm / mp_.total_yaw_inertia_kgm2;
  const double radius = def_.wheel_radius_m;
  double brake_power = 0.0;
  std::array<double, kCarWheels> brake_nm{};
  for (int i = 0; i < kCarWheels; ++i) {
    const double omega = std::max(y[6 + i], 0.0);
    const double fx = e.wheels[i].force.fx_n;
    // Friction brake (see header), as AnalyticPlant; the ripple is part of its capacity
    // (brake_disturbance.h).
    const double cap = def_.disturbance.BrakeCapacity(tb_[i], t_s);
    // Rolling resistance resists the spin like a second friction torque (see header); held at
    // ω = 0 the two share the holding torque in proportion to their capacities.
    const double rr_cap = def_.rolling_resistance_coefficient * e.wheels[i].slip.fz_n * radius;
    double tb_f = cap, rr = rr_cap;
    if (omega <= 0.0) {
      const double total = cap + rr_cap;
      const double held = std::clamp(radius * fx + drive_[i], -total, total);
      tb_f = total > 0.0 ? held * (cap / total) : 0.0;
      rr = held - tb_f;
    }
    d[6 + i] =
        (radius * fx - tb_f) / def_.wheel_inertia_kgm2 + (drive_[i] - rr) / def_.wheel_inertia_kgm2;
    brake_power += tb_f * omega;
    brake_nm[i] = tb_f;
  }
  if (def_.load_transfer == LoadTransfer::kDynamic) {
    // Heave, pitch and roll of the sprung body and each wheel's vertical motion (see header).
    const double g = def_.gravity_mps2, mw = def_.wheel_mass_kg;
    const double arm = sprung_cg_height_m_ - radius;  // the sprung CG above the hubs
    const double theta = y[kBody + 1], phi = y[kBody + 2];
    double lift = 0.0, pitch = 0.0, roll = 0.0;
    for (int i = 0; i < kCarWheels; ++i) {
      const auto& w = e.wheels[i];
      const double spring = e.spring_n[i];
      // What the hub passes to the body: the tire's force less what the wheel's own mass needs.
      // The wheel moves with the whole car, whose acceleration the drag adds to.
      const double hx = w.fbx_n - mw * (e.accel.x + e.drag_x_n / m),
                   hy = w.fby_n - mw * (e.accel.y + e.drag_y_n / m);
      lift += spring;
      // The brake's reaction and the drive shaft's (docs/design.md §9) about the wheel's axle.
      pitch += -body_[i].x_m * spring - arm * hx + (brake_nm[i] - drive_[i]) * w.steer_cos;
      roll += body_[i].y_m * spring + arm * hy + radius * w.fby_n;
      d[kBody + 6 + i] = y[kBody + 10 + i];
      d[kBody + 10 + i] = (w.slip.fz_n - spring) / mw - g;
    }
    // The springs' tilted line of action, held at the hubs by the joints: the body is an inverted
    // pendulum about the hubs' height (docs/design.md §9).
    pitch += arm * lift * theta;
    roll += arm * lift * phi;
    d[kBody] = y[kBody + 3];
    d[kBody + 1] = y[kBody + 4];
    d[kBody + 2] = y[kBody + 5];
    d[kBody + 3] = lift / sprung_mass_kg_ - g;
    d[kBody + 4] = pitch / def_.pitch_inertia_kgm2;
    d[kBody + 5] = roll / def_.roll_inertia_kgm2;
  }
  d[10] = e.fx_body_n * c_psi - e.fy_body_n * s_psi;
  d[11] = e.fx_body_n * s_psi + e.fy_body_n * c_psi;
  d[12] = brake_power;
  return d;
}

void DoubleTrackPlant::Advance(const std::array<double, kCarWheels>& brake_torque_nm,
                               double steer_rad) {
  tb_ = brake_torque_nm;
  if (!last_valid_ || steer_rad != steer_) {
    steer_ = steer_rad;
    steer_cos_ = std::cos(steer_rad);
    steer_sin_ = std::sin(steer_rad);
    last_valid_ = false;  // the cached evaluation was made at the old δ
  }
  if (scheme_ == CarStepScheme::kFixed) {
    Step(h_);
    return;
  }
  if (!CacheHolds()) {
    Evaluate(y_, accel_, last_);
    last_guess_ = accel_;
    last_valid_ = true;
  }
  if (scheme_ == CarStepScheme::kExponential) {
    // The spins' linear part is exact in it: only the body's modes bound the step.
    const int n =
        std::max(1, static_cast<int>(std::ceil(h_ * body_rate_max_ / kExponentialStepBound)));
    for (int p = 0; p < n; ++p) StepExponential(h_ / n);
    return;
  }
  const int parts = PartsFor(last_);
  for (int p = 0; p < parts; ++p) Step(h_ / parts);
}

int DoubleTrackPlant::PartsFor(const Eval& e) const {
  // The wheel spin's rate J ω' = R Fx linearised about zero slip (the steepest μ' any surface
  // gives), at each wheel's load and hub speed (docs/design.md §9, "Step control in the analytic
  // car"); the body's modes do not change with the state.
  const double radius = def_.wheel_radius_m;
  double rate = body_rate_max_;
  for (int i = 0; i < kCarWheels; ++i) {
    const auto& w = e.wheels[i];
    const double v = std::max(std::abs(w.vx_mps), def_.slip_speed_floor_mps);
    rate = std::max(rate,
                    w.slip.fz_n * mu_slope_max_ * radius * radius / (def_.wheel_inertia_kgm2 * v));
  }
  const double parts = std::ceil(h_ * rate / kAdaptiveStepBound);
  if (!(parts <= kMaxAdaptiveParts)) {
    throw std::runtime_error("double-track plant: the step control needs " + std::to_string(parts) +
                             " RK4 steps in one period of " + std::to_string(h_) +
                             " s at t = " + std::to_string(t_) +
                             " s (a wheel load or a slip stiffness far beyond a car's)");
  }
  return std::max(1, static_cast<int>(parts));
}

void DoubleTrackPlant::HeadingTrig(double psi, double& c, double& s) const {
  // The stages' headings differ from the step's start by h r, well under 1e-2 rad: there the
  // angle-addition form with sin and cos of the difference to their fifth and sixth powers is
  // exact to rounding (the first term left out is below 1e-18), and costs no libm call.
  const double d = psi - psi0_;
  if (d == 0.0) {
    c = cos_psi0_;
    s = sin_psi0_;
    return;
  }
  if (std::abs(d) < 1e-2) {
    const double d2 = d * d;
    const double sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0));
    const double cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0));
    c = cos_psi0_ * cd - sin_psi0_ * sd;
    s = sin_psi0_ * cd + cos_psi0_ * sd;
    return;
  }
  c = std::cos(psi);
  s = std::sin(psi);
}

void DoubleTrackPlant::SetHeadingReference(double psi) {
  if (psi == psi0_) return;
  psi0_ = psi;
  cos_psi0_ = std::cos(psi);
  sin_psi0_ = std::sin(psi);
}

void DoubleTrackPlant::Step(double h) {
  auto axpy = [](const Y& a, double s, const Y& b) {
    Y out;
    for (size_t i = 0; i < out.size(); ++i) out[i] = a[i] + s * b[i];
    return out;
  };
  // kFixedPoint: each stage warm-starts from the previous one. kPreviousStep: every stage uses
  // the loads of accel_, the acceleration left by the previous step.
  const bool lagged = solve_ == LoadTransferSolve::kPreviousStep;
  Accel warm = accel_;
  auto stage = [&](const Y& y, double t_s) {
    Evaluate(y, lagged ? accel_ : warm, stage_);
    warm = stage_.accel;
    return Derivative(stage_, y, t_s);
  };
  const Eval& start = BeginStep();
  warm = start.accel;
  const Y k1 = Derivative(start, y_, t_);
  const Y k2 = stage(axpy(y_, 0.5 * h, k1), t_ + 0.5 * h);
  const Y k3 = stage(axpy(y_, 0.5 * h, k2), t_ + 0.5 * h);
  const Y k4 = stage(axpy(y_, h, k3), t_ + h);
  for (size_t i = 0; i < y_.size(); ++i) {
    y_[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  EndStep(h, warm);
}

const DoubleTrackPlant::Eval& DoubleTrackPlant::BeginStep() {
  SetHeadingReference(y_[2]);
  // The start is the last step's end when δ, the relaxation states and the guess are unchanged.
  if (!CacheHolds()) {
    Evaluate(y_, accel_, last_);
    last_guess_ = accel_;
  }
  last_valid_ = false;  // last_ is the start's evaluation until EndStep replaces it
  return last_;
}

void DoubleTrackPlant::EndStep(double h, Accel warm) {
  const Eval& start = last_;  // still the step's start here
  for (int i = 0; i < kCarWheels; ++i) {
    y_[6 + i] = std::max(y_[6 + i], 0.0);  // the friction brake cannot reverse the wheel
    const auto& w = start.wheels[i];
    relax_[i].Track({w.vx_mps, w.vy_mps, w.omega_radps * def_.wheel_radius_m}, h,
                    def_.slip_speed_floor_mps, *w.tire);
  }
  t_ += h;
  ++steps_;
  // kPreviousStep: the acceleration of the new state under the loads just used (one evaluation
  // per step, one step of lag); kFixedPoint: the last stage's converged value, a warm start.
  if (solve_ == LoadTransferSolve::kPreviousStep) {
    accel_ = Evaluate(y_, accel_).accel;
    return;
  }
  accel_ = warm;
  // The end state's evaluation, as State() and the next step's start make it.
  Evaluate(y_, accel_, last_);
  last_guess_ = accel_;
  last_valid_ = true;
}

std::array<double, kCarWheels> DoubleTrackPlant::WheelSpinRates(const Eval& e) const {
  const double radius = def_.wheel_radius_m;
  std::array<double, kCarWheels> rate{};
  for (int i = 0; i < kCarWheels; ++i) {
    const auto& w = e.wheels[i];
    // J ω' = R Fx(κ) with ∂κ/∂ω = −R / max(|vx|, v_floor) (tire/relaxation.h, either side of
    // the floor) and ∂Fx/∂κ of the resultant-slip force (tire_model.h) at its slip s, with
    // sL = κ cos α and sS = sin α: Fz cos α (μ'(s) sL²/s² + μ(s)/s · sS²/s²); clamped at 0 past
    // the peak, where the spin is unstable and the scheme is Heun's on it. Exact for the μ(s)
    // curves; for a model with its own combined slip (Pacejka) it is an estimate, which the
    // scheme allows (second order for any A).
    const double ca = w.slip.cos_slip_angle, sa = w.slip.sin_slip_angle;
    const double sl = w.slip.slip_ratio * ca;
    const double s = std::sqrt(sl * sl + sa * sa);  // both parts at most 1 in size
    double dfx = 0.0;
    if (s > 0.0) {
      // μ(s) Fz is the force's size, already evaluated.
      const double force_n = std::sqrt(w.force.fx_n * w.force.fx_n + w.force.fy_n * w.force.fy_n);
      // A scaled rear tyre: μ' of the road's curve at its unscaled μ, times the scale.
      const double grip = GripScale(def_, i);
      const double slope = w.slip.fz_n > 0.0
                               ? grip * w.tire->MuSlopeGivenMu(s, force_n / (w.slip.fz_n * grip))
                               : 0.0;
      dfx = ca * (w.slip.fz_n * slope * sl * sl + force_n / s * sa * sa) / (s * s);
    } else {
      dfx = w.slip.fz_n * w.tire->MuSlope(0.0) * GripScale(def_, i);
    }
    const double v = std::max(std::abs(w.vx_mps), def_.slip_speed_floor_mps);
    rate[i] = -radius * radius * std::max(dfx, 0.0) / (def_.wheel_inertia_kgm2 * v);
  }
  return rate;
}

namespace {

// φ1(z) = (e^z − 1)/z, φ2(z) = (e^z − 1 − z)/z² and φ3(z) = (φ2(z) − ½)/z (φ1(0) = 1, φ2(0) = ½,
// φ3(0) = 1/6). Below |z| = 0.1, where the closed forms would cancel, φ3 by its series
// Σ z^j/(j + 3)! to j = 8 (the first term left out is below 1e-16 of it), then φ2 = ½ + z φ3
// and φ1 = 1 + z φ2.
struct Phi {
  double phi1 = 1.0, phi2 = 0.5, phi3 = 1.0 / 6.0;
};
Phi PhiFunctions(double z) {
  if (std::abs(z) < 0.1) {
    double p3 = 1.0 / 39916800.0;  // 1/11!
    for (double f : {3628800.0, 362880.0, 40320.0, 5040.0, 720.0, 120.0, 24.0, 6.0}) {
      p3 = 1.0 / f + z * p3;
    }
    const double p2 = 0.5 + z * p3;
    return {1.0 + z * p2, p2, p3};
  }
  const double e = std::expm1(z);
  const double p2 = (e - z) / (z * z);
  return {e / z, p2, (p2 - 0.5) / z};
}

}  // namespace

void DoubleTrackPlant::StepExponential(double h) {
  // The exponential time differencing scheme ETD2RK (Cox and Matthews, J. Comput. Phys. 176,
  // 2002) on f(y) = A y + g(y), A the wheel spins' own rates (diagonal, WheelSpinRates; 0 for
  // every other state):
  //   u = y_n + h φ1(hA) f(y_n)       y_n+1 = u + h φ2(hA) (g(u) − g(y_n))
  // with g(u) − g(y_n) = f(u) − f(y_n) − A (u − y_n). It is second order for any A; where A is
  // 0 (the body, the ledger) it is Heun's method, and on the spin's linear part it is exact, so
  // the stiff spin at walking pace neither limits the step nor overshoots free rolling (the
  // factor e^{ha} is positive at every rate). Two evaluations per step, the second of which is
  // the next step's first (docs/design.md §9, "Step control in the analytic car").
  const bool lagged = solve_ == LoadTransferSolve::kPreviousStep;
  const Eval& start = BeginStep();
  const std::array<double, kCarWheels> rate = WheelSpinRates(start);
  std::array<Phi, kCarWheels> phi{};
  for (int i = 0; i < kCarWheels; ++i) phi[i] = PhiFunctions(h * rate[i]);
  // A's coupling column per wheel: how the body's planar rates and the impulse ledger move with
  // the spin through the tire's Fx, ∂Fx/∂ω = J a / R (the lateral force's share left out). With
  // A = [[D, 0], [C, 0]] the scheme's φ-matrices are block triangular:
  //   φ1(hA) h = [[h φ1(hD), 0], [h² C φ2(hD), h]]     φ2(hA) = [[φ2(hD), 0], [h C φ3(hD), ½]]
  // (PhiFunctions), so the body takes up the spin's transient within the step.
  constexpr std::array<int, 5> kCoupled = {3, 4, 5, 10, 11};
  std::array<std::array<double, 5>, kCarWheels> c{};
  for (int i = 0; i < kCarWheels; ++i) {
    const auto& w = start.wheels[i];
    const double k = def_.wheel_inertia_kgm2 * rate[i] / def_.wheel_radius_m;  // ∂Fx/∂ω
    const double c_d = w.steer_cos, s_d = w.steer_sin;
    const double m = def_.mass_kg;
    c[i] = {-c_d * k / m, -s_d * k / m,
            (-mp_.hub_x_m[i] * s_d + mp_.hub_y_m[i] * c_d) * k / mp_.total_yaw_inertia_kgm2,
            (-c_d * start.cos_psi + s_d * start.sin_psi) * k,
            (-c_d * start.sin_psi - s_d * start.cos_psi) * k};
  }
  const Y f0 = Derivative(start, y_, t_);
  Y u;
  for (size_t j = 0; j < u.size(); ++j) u[j] = y_[j] + h * f0[j];
  for (int i = 0; i < kCarWheels; ++i) {
    u[6 + i] = y_[6 + i] + h * phi[i].phi1 * f0[6 + i];
    for (size_t b = 0; b < kCoupled.size(); ++b) {
      u[kCoupled[b]] += h * h * c[i][b] * phi[i].phi2 * f0[6 + i];
    }
  }
  Evaluate(u, lagged ? accel_ : start.accel, stage_);
  const Accel warm = stage_.accel;
  const Y f1 = Derivative(stage_, u, t_ + h);
  // Δ = g(u) − g(y_n) = f(u) − f(y_n) − A (u − y_n), folded into the update in place.
  std::array<double, kCarWheels> du{};
  for (int i = 0; i < kCarWheels; ++i) du[i] = u[6 + i] - y_[6 + i];
  for (size_t j = 0; j < y_.size(); ++j) y_[j] = u[j] + 0.5 * h * (f1[j] - f0[j]);
  for (int i = 0; i < kCarWheels; ++i) {
    const int k = 6 + i;
    const double delta_w = f1[k] - f0[k] - rate[i] * du[i];
    y_[k] = u[k] + h * phi[i].phi2 * delta_w;
    const double body = h * (h * phi[i].phi3 * delta_w - 0.5 * du[i]);
    for (size_t b = 0; b < kCoupled.size(); ++b) y_[kCoupled[b]] += c[i][b] * body;
  }
  EndStep(h, warm);
}

CarState DoubleTrackPlant::State() const {
  Eval fresh;
  const bool cached = CacheHolds();
  if (!cached) Evaluate(y_, accel_, fresh);
  const Eval& e = cached ? last_ : fresh;
  CarState s;
  s.t_s = t_;
  s.x_m = y_[0];
  s.y_m = y_[1];
  s.yaw_rad = y_[2];
  s.vx_mps = y_[3];
  s.vy_mps = y_[4];
  // Speeds and forces of a car cannot overflow a square: no hypot's scaling (here and below).
  s.speed_mps = std::sqrt(y_[3] * y_[3] + y_[4] * y_[4]);
  s.yaw_rate_radps = y_[5];
  // The body's attitude (zero under the quasi-static transfer) and the whole car's CG height.
  s.pitch_rad = y_[kBody + 1];
  s.roll_rad = y_[kBody + 2];
  double dz = sprung_mass_kg_ * y_[kBody];
  for (int i = 0; i < kCarWheels; ++i) dz += def_.wheel_mass_kg * y_[kBody + 6 + i];
  s.cg_height_m = def_.cg_height_m + dz / def_.mass_kg;
  s.support_lost = e.support_lost;  // its loads, clipped, are the state's: ≥ 2 wheels at 0
  for (int i = 0; i < kCarWheels; ++i) {
    const auto& w = e.wheels[i];
    auto& o = s.wheels[i];
    o.steer_rad = w.steer_rad;
    o.omega_radps = y_[6 + i];
    o.hub_speed_mps = w.vx_mps;
    o.lateral_speed_mps = w.vy_mps;
    o.slip = w.slip.slip_ratio;
    o.slip_angle_rad =
        TireSlipAngle(w.vx_mps, w.vy_mps, relax_[i].tan_slip_angle(), def_.slip_speed_floor_mps);
    o.fx_n = w.force.fx_n;
    o.fy_n = w.force.fy_n;
    o.fz_n = w.slip.fz_n;
    o.mu = o.fz_n > 0.0 ? std::sqrt(o.fx_n * o.fx_n + o.fy_n * o.fy_n) / o.fz_n : 0.0;
    o.brake_torque_nm = tb_[i];
    o.drive_torque_nm = drive_[i];
    o.contact_x_m = w.contact_x_m;
    o.contact_y_m = w.contact_y_m;
    o.optimal_slip = w.tire->OptimalSlip();
    o.mu_max = w.tire->MuMax() * GripScale(def_, i);
  }
  return s;
}

CarLedger DoubleTrackPlant::Ledger() const {
  CarLedger l;
  l.tire_impulse_x_ns = y_[10];
  l.tire_impulse_y_ns = y_[11];
  const double c_psi = std::cos(y_[2]), s_psi = std::sin(y_[2]);
  l.momentum_x_nsx = def_.mass_kg * (y_[3] * c_psi - y_[4] * s_psi);
  l.momentum_y_nsx = def_.mass_kg * (y_[3] * s_psi + y_[4] * c_psi);
  l.brake_work_j = y_[12];
  return l;
}

}  // namespace brakelab
