#include "brakelab/controller/baselines.h"

#include <algorithm>
#include <cmath>

#include "brakelab/common/config_error.h"
#include "brakelab/controller/slip_rate_estimator.h"

namespace brakelab {
namespace {

class BangBang final : public BrakeController {
 public:
  explicit BangBang(const BangBangDef& def) : def_(def) {}
  void Reset() override {
    r_ = 0.0;
    tb_ = 0.0;
    diag_ = {};
  }
  double Compute(const BrakeMeasurement& m, double ts) override {
    const double slip =
        BrakingSlip(m.v_mps, m.omega_radps, def_.wheel_radius_m, def_.slip_speed_floor_mps);
    const double sigma = slip < m.slip_ref ? 1.0 : -1.0;
    const double target = sigma * def_.rate_nmps;
    r_ = target + (r_ - target) * std::exp(-ts / def_.lag_s);
    // Within reach of the torque the brake delivers (brake_controller.h).
    tb_ = std::clamp(IntegrationBaseNm(tb_, m.brake_torque_nm) + r_ * ts, 0.0, def_.max_torque_nm);
    diag_.valid = true;
    diag_.slip = slip;
    diag_.u = r_;
    return tb_;
  }
  std::string Name() const override { return "bang_bang"; }
  ControllerDiagnostics Diagnostics() const override { return diag_; }

 private:
  BangBangDef def_;
  double r_ = 0.0, tb_ = 0.0;
  ControllerDiagnostics diag_;
};

class Pid final : public BrakeController {
 public:
  explicit Pid(const PidDef& def) : def_(def), rate_(def.slip_rate_filter_s) {}
  void Reset() override {
    integral_ = 0.0;
    rate_.Reset();
    diag_ = {};
  }
  double Compute(const BrakeMeasurement& m, double ts) override {
    const double slip =
        BrakingSlip(m.v_mps, m.omega_radps, def_.wheel_radius_m, def_.slip_speed_floor_mps);
    const double x2 = rate_.Update(slip, ts);
    const double e = m.slip_ref - slip;
    const double unsat = def_.kp * e + integral_ - def_.kd * x2;
    const double out = std::clamp(unsat, 0.0, def_.max_torque_nm);
    // Anti-windup: integrate unless saturated and the error pushes further into saturation.
    const bool high = unsat >= def_.max_torque_nm && e > 0.0;
    const bool low = unsat <= 0.0 && e < 0.0;
    if (!high && !low) integral_ += def_.ki * e * ts;
    integral_ = std::clamp(integral_, -def_.max_torque_nm, 2.0 * def_.max_torque_nm);
    diag_.valid = true;
    diag_.slip = slip;
    diag_.slip_rate = x2;
    return out;
  }
  std::string Name() const override { return "pid"; }
  ControllerDiagnostics Diagnostics() const override { return diag_; }

 private:
  PidDef def_;
  SlipRateEstimator rate_;
  double integral_ = 0.0;
  ControllerDiagnostics diag_;
};

}  // namespace

std::unique_ptr<BrakeController> MakeBangBang(const BangBangDef& def) {
  RequirePositive(def.rate_nmps, "controller.bang_bang.rate_nmps");
  RequirePositive(def.lag_s, "controller.bang_bang.lag_s");
  RequirePositive(def.wheel_radius_m, "controller.model_wheel_radius_m");
  RequirePositive(def.max_torque_nm, "brake.max_torque_nm");
  return std::make_unique<BangBang>(def);
}

std::unique_ptr<BrakeController> MakePid(const PidDef& def) {
  RequireNonNegative(def.kp, "controller.pid.kp");
  RequireNonNegative(def.ki, "controller.pid.ki");
  RequireNonNegative(def.kd, "controller.pid.kd");
  RequireNonNegative(def.slip_rate_filter_s, "controller.pid.slip_rate_filter_s");
  RequirePositive(def.wheel_radius_m, "controller.model_wheel_radius_m");
  RequirePositive(def.max_torque_nm, "brake.max_torque_nm");
  return std::make_unique<Pid>(def);
}

}  // namespace brakelab
