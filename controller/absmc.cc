#include "brakelab/controller/absmc.h"

#include <algorithm>
#include <cmath>

#include "brakelab/common/config_error.h"
#include "brakelab/controller/slip.h"
#include "brakelab/controller/slip_rate_estimator.h"

namespace brakelab {
namespace {

class Absmc final : public BrakeController {
 public:
  Absmc(const AbsmcDef& def, std::unique_ptr<DisturbanceObserver> observer)
      : def_(def), observer_(std::move(observer)), rate_(def.slip_rate_filter_s) {
    Reset();
  }

  void Reset() override {
    observer_->Reset();
    rate_.Reset();
    theta_hat_ = def_.theta0;
    delta_hat_ = 0.0;
    tb_ = 0.0;
    diag_ = {};
  }

  double Compute(const BrakeMeasurement& m, double ts) override {
    const NominalModel& nm = def_.model;
    const double x1 =
        BrakingSlip(m.v_mps, m.omega_radps, nm.wheel_radius_m, nm.slip_speed_floor_mps);
    const double x2 = rate_.Update(x1, ts);
    const SlipDynamics fg = EvaluateSlipDynamics(nm, x1, x2, m.v_mps);
    if (m.v_mps < def_.hold_speed_mps && tb_ > 0.0) {
      // Torque hold below the hold speed: a fixed torque on the rising side of μ(λ) is a stable
      // slip equilibrium at any speed, where the sampled loop is not.
      diag_ = {true, x1,   x2,  diag_.e1,   diag_.e2,   diag_.s,
               fg.f, fg.g, 0.0, theta_hat_, delta_hat_, diag_.d_hat};
      return tb_;
    }

    // Backstepping errors (docs/design.md §3: φ = −k1 e1; the paper's eq. 25 drops the sign).
    const double e1 = x1 - m.slip_ref;
    const double e1_dot = x2 - m.slip_ref_rate;
    const double e2 = e1_dot + def_.k1 * e1;
    const double s = def_.k2 * e1 + e2;
    const double gs = s / (std::abs(s) + def_.eta);

    ObserverInput in{x2, fg.f, fg.g, theta_hat_, 0.0, e1, e2, s};
    const double d_hat = observer_->Estimate(in);

    // Control law (corrected paper eq. 31): makes s' = F θ̃ + D̃ − ρ1 s − (ρ2 + δ̂) g(s).
    const double u = (-(def_.k1 + def_.k2) * e1_dot - fg.f * theta_hat_ - d_hat + m.slip_ref_accel -
                      def_.rho1 * s - (def_.rho2 + delta_hat_) * gs) /
                     fg.g;
    // Tb' = u, held within reach of the torque the brake delivers (brake_controller.h).
    const double base = IntegrationBaseNm(tb_, m.brake_torque_nm);
    const double tb_next = std::clamp(base + u * ts, 0.0, def_.max_torque_nm);
    const double u_applied = (tb_next - base) / ts;
    tb_ = tb_next;

    // Adaptation (paper eq. 34; δ̂ law as derived in controller/README.md), with projection.
    theta_hat_ =
        std::clamp(theta_hat_ + ts * def_.gamma1 * s * fg.f, def_.theta_min, def_.theta_max);
    delta_hat_ = std::clamp(delta_hat_ + ts * def_.gamma2 * s * gs, 0.0, def_.delta_max);
    in.u = u_applied;
    observer_->Advance(in, ts);

    diag_ = {true, x1, x2, e1, e2, s, fg.f, fg.g, u_applied, theta_hat_, delta_hat_, d_hat};
    return tb_;
  }

  std::string Name() const override { return std::string("absmc_") + ObserverName(def_.observer); }
  ControllerDiagnostics Diagnostics() const override { return diag_; }

 private:
  AbsmcDef def_;
  std::unique_ptr<DisturbanceObserver> observer_;
  SlipRateEstimator rate_;
  double theta_hat_ = 1.0, delta_hat_ = 0.0, tb_ = 0.0;
  ControllerDiagnostics diag_;
};

}  // namespace

const char* ObserverName(ObserverType type) {
  switch (type) {
    case ObserverType::kNdo:
      return "ndo";
    case ObserverType::kRbf:
      return "rbf";
    case ObserverType::kNone:
      return "none";
  }
  return "?";
}

void ValidateAbsmcDef(const AbsmcDef& d) {
  RequirePositive(d.k1, "controller.k1");
  RequirePositive(d.k2, "controller.k2");
  RequirePositive(d.rho1, "controller.rho1");
  RequireNonNegative(d.rho2, "controller.rho2");
  RequirePositive(d.eta, "controller.eta");
  RequireNonNegative(d.gamma1, "controller.gamma1");
  RequireNonNegative(d.gamma2, "controller.gamma2");
  RequirePositive(d.theta_min, "controller.theta_min");
  RequireNonNegative(d.hold_speed_mps, "controller.hold_speed_mps");
  if (!(d.theta_max > d.theta_min))
    throw ConfigError("controller.theta_max", "a value above controller.theta_min");
  RequireInRange(d.theta0, d.theta_min, d.theta_max, "controller.theta0");
  RequireNonNegative(d.delta_max, "controller.delta_max");
  RequireNonNegative(d.slip_rate_filter_s, "controller.slip_rate_filter_s");
  RequirePositive(d.max_torque_nm, "brake.max_torque_nm");
  // Negative definiteness of V' (docs/design.md §3): det S = ρ1 (k1 + k2) − 1/4 > 0. The paper's
  // condition 4ρ1(k1 − k2) − 1 > 0 carries the sign slip of its eq. 37.
  if (!(4.0 * d.rho1 * (d.k1 + d.k2) > 1.0)) {
    throw ConfigError("controller.rho1", "4·rho1·(k1 + k2) > 1 (Lyapunov condition)");
  }
  ValidateNominalModel(d.model);
}

std::unique_ptr<BrakeController> MakeAbsmc(const AbsmcDef& def) {
  ValidateAbsmcDef(def);
  std::unique_ptr<DisturbanceObserver> obs;
  switch (def.observer) {
    case ObserverType::kNdo:
      obs = MakeNdo(def.ndo);
      break;
    case ObserverType::kRbf:
      obs = MakeRbfObserver(def.rbf);
      break;
    case ObserverType::kNone:
      obs = MakeNoObserver();
      break;
  }
  return std::make_unique<Absmc>(def, std::move(obs));
}

double AbsmcLyapunov(const AbsmcDef& def, const ControllerDiagnostics& d, double theta_true) {
  const double th = theta_true - d.theta_hat;
  const double de = def.delta_max - d.delta_hat;
  double v = 0.5 * d.e1 * d.e1 + 0.5 * d.s * d.s;
  if (def.gamma1 > 0.0) v += th * th / (2.0 * def.gamma1);
  if (def.gamma2 > 0.0) v += de * de / (2.0 * def.gamma2);
  return v;
}

}  // namespace brakelab
