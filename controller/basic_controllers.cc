#include "brakelab/controller/basic_controllers.h"

#include <algorithm>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

class ConstantBrake final : public BrakeController {
 public:
  bool IsAbs() const override { return false; }
  explicit ConstantBrake(double torque_nm) : torque_nm_(torque_nm) {}
  void Reset() override {}
  double Compute(const BrakeMeasurement&, double) override { return torque_nm_; }
  std::string Name() const override { return "constant"; }

 private:
  double torque_nm_;
};

class RampBrake final : public BrakeController {
 public:
  bool IsAbs() const override { return false; }
  explicit RampBrake(const RampBrakeDef& def) : def_(def) {}
  void Reset() override {}
  double Compute(const BrakeMeasurement& m, double) override {
    return std::min(def_.torque_nm, def_.rate_nmps * std::max(m.t_s, 0.0));
  }
  std::string Name() const override { return "ramp"; }

 private:
  RampBrakeDef def_;
};

}  // namespace

std::unique_ptr<BrakeController> MakeConstantBrake(const ConstantBrakeDef& def) {
  RequireNonNegative(def.torque_nm, "controller.torque_nm");
  return std::make_unique<ConstantBrake>(def.torque_nm);
}

std::unique_ptr<BrakeController> MakeRampBrake(const RampBrakeDef& def) {
  RequireNonNegative(def.torque_nm, "controller.torque_nm");
  RequirePositive(def.rate_nmps, "controller.rate_nmps");
  return std::make_unique<RampBrake>(def);
}

std::unique_ptr<BrakeController> MakeLockBrake(const LockBrakeDef& def) {
  RequirePositive(def.max_torque_nm, "brake.max_torque_nm");
  // Lock is a constant command at the actuator's limit; the name differs in summaries.
  class LockBrake final : public BrakeController {
   public:
    bool IsAbs() const override { return false; }
    explicit LockBrake(double t) : t_(t) {}
    void Reset() override {}
    double Compute(const BrakeMeasurement&, double) override { return t_; }
    std::string Name() const override { return "lock"; }

   private:
    double t_;
  };
  return std::make_unique<LockBrake>(def.max_torque_nm);
}

}  // namespace brakelab
