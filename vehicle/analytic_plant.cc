#include "brakelab/vehicle/analytic_plant.h"

#include <algorithm>
#include <cmath>

#include "brakelab/common/config_error.h"

namespace brakelab {

AnalyticPlant::AnalyticPlant(const QuarterCarDef& def, Road road, double step_s)
    : def_(def), road_(std::move(road)), h_(step_s) {
  ValidateQuarterCarDef(def);
  relax_ = SlipRelaxation(def.relaxation);
  RequirePositive(step_s, "sim.physics_step_s");
  y_ = {0.0, def.initial_speed_mps, def.initial_speed_mps / def.wheel_radius_m, 0.0, 0.0, 0.0};
}

double AnalyticPlant::TireSlip(double v_mps, double omega_radps) const {
  return TireSlipRatio(v_mps, omega_radps * def_.wheel_radius_m, relax_.slip_ratio(),
                       def_.slip_speed_floor_mps);
}

AnalyticPlant::Y AnalyticPlant::Derivative(const Y& y, double t_s, double tb_nm) const {
  const double v = y[1];
  const double w = std::max(y[2], 0.0);
  const double r = def_.wheel_radius_m;
  const double fz = def_.mass_kg * def_.gravity_mps2;
  const double fx = fz * road_.TireAt(y[0]).Mu(TireSlip(v, w));
  // Friction brake (see header): full capacity while spinning, a holding torque of at most the
  // capacity at rest. The ripple is part of the capacity (quarter_car_def.h).
  const double cap = def_.disturbance.BrakeCapacity(tb_nm, t_s);
  double tb_f = cap;
  if (w <= 0.0) tb_f = std::clamp(r * fx, -cap, cap);
  return {v,  -fx / def_.mass_kg, (r * fx - tb_f) / def_.wheel_inertia_kgm2,
          fx, tb_f * w,           fx * (v - w * r)};
}

void AnalyticPlant::Advance(double brake_torque_nm) {
  tb_ = brake_torque_nm;
  const WheelVelocity start{y_[1], 0.0, y_[2] * def_.wheel_radius_m};
  const TireModel& start_tire = road_.TireAt(y_[0]);
  auto axpy = [](const Y& a, double s, const Y& b) {
    Y out;
    for (size_t i = 0; i < out.size(); ++i) out[i] = a[i] + s * b[i];
    return out;
  };
  const Y k1 = Derivative(y_, t_, tb_);
  const Y k2 = Derivative(axpy(y_, 0.5 * h_, k1), t_ + 0.5 * h_, tb_);
  const Y k3 = Derivative(axpy(y_, 0.5 * h_, k2), t_ + 0.5 * h_, tb_);
  const Y k4 = Derivative(axpy(y_, h_, k3), t_ + h_, tb_);
  for (size_t i = 0; i < y_.size(); ++i) {
    y_[i] += h_ / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  y_[2] = std::max(y_[2], 0.0);  // the friction brake cannot reverse the wheel
  relax_.Track(start, h_, def_.slip_speed_floor_mps, start_tire);
  t_ += h_;
}

PlantState AnalyticPlant::State() const {
  PlantState s;
  s.t_s = t_;
  s.x_m = y_[0];
  s.v_mps = y_[1];
  s.omega_radps = y_[2];
  s.rolling_speed_mps = y_[2] * def_.wheel_radius_m;
  s.slip = TireSlip(s.v_mps, s.omega_radps);
  const TireModel& tire = road_.TireAt(s.x_m);
  s.mu = tire.Mu(s.slip);
  s.theta = tire.theta();
  s.optimal_slip = tire.OptimalSlip();
  s.fz_n = def_.mass_kg * def_.gravity_mps2;
  s.fx_n = s.fz_n * s.mu;
  s.brake_torque_nm = tb_;
  return s;
}

PlantLedger AnalyticPlant::Ledger() const {
  PlantLedger l;
  l.tire_impulse_ns = y_[3];
  l.brake_work_j = y_[4];
  l.slip_work_j = y_[5];
  l.mechanical_energy_j =
      0.5 * def_.mass_kg * y_[1] * y_[1] + 0.5 * def_.wheel_inertia_kgm2 * y_[2] * y_[2];
  l.momentum_nsx = def_.mass_kg * y_[1];
  return l;
}

}  // namespace brakelab
