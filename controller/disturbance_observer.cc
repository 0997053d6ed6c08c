#include "brakelab/controller/disturbance_observer.h"

#include <cmath>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

class Ndo final : public DisturbanceObserver {
 public:
  explicit Ndo(const NdoDef& def) : kappa_(def.kappa) {}
  void Reset() override { z_ = 0.0; }
  // D̂ = z + κ x2 (paper eq. 18, β = κ x2).
  double Estimate(const ObserverInput& in) const override { return z_ + kappa_ * in.x2; }
  void Advance(const ObserverInput& in, double dt) override {
    // z' = −κ z − κ (F θ̂ + G u + κ x2): exact over dt with the bracket held.
    const double forcing = in.f * in.theta_hat + in.g * in.u + kappa_ * in.x2;
    if (dt != decay_dt_s_) {  // the period is fixed: e^{−κ dt} once, not every step
      decay_dt_s_ = dt;
      decay_ = std::exp(-kappa_ * dt);
    }
    const double a = decay_;
    z_ = a * z_ - (1.0 - a) * forcing;
  }
  std::string Name() const override { return "ndo"; }

 private:
  double kappa_;
  double z_ = 0.0;
  double decay_dt_s_ = -1.0, decay_ = 0.0;  // e^{−κ dt} at the last dt
};

class Rbf final : public DisturbanceObserver {
 public:
  explicit Rbf(const RbfDef& def) : def_(def) {
    const int n = def.grid;
    centres_.resize(n * n, 2);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const double a = n == 1 ? 0.0 : -1.0 + 2.0 * i / (n - 1);
        const double b = n == 1 ? 0.0 : -1.0 + 2.0 * j / (n - 1);
        centres_.row(i * n + j) << a, b;
      }
    }
    Reset();
  }
  void Reset() override { w_ = Eigen::VectorXd::Zero(centres_.rows()); }
  double Estimate(const ObserverInput& in) const override { return w_.dot(Basis(in.e1, in.e2)); }
  void Advance(const ObserverInput& in, double dt) override {
    const Eigen::VectorXd h = Basis(in.e1, in.e2);
    // Ŵ' = Γ (s h − σ Ŵ), integrated exactly for the leakage part (stable for any σ dt).
    const double a = std::exp(-def_.gain * def_.leakage * dt);
    const double k = def_.leakage > 0.0 ? (1.0 - a) / (def_.gain * def_.leakage) : dt;
    w_ = a * w_ + def_.gain * k * in.s * h;
  }
  std::string Name() const override { return "rbf"; }
  const Eigen::VectorXd& weights() const { return w_; }

 private:
  Eigen::VectorXd Basis(double e1, double e2) const {
    const Eigen::RowVector2d xi(e1 / def_.e1_scale, e2 / def_.e2_scale);
    const double inv = 1.0 / (2.0 * def_.width * def_.width);
    Eigen::VectorXd h(centres_.rows());
    for (Eigen::Index j = 0; j < centres_.rows(); ++j) {
      h(j) = std::exp(-(xi - centres_.row(j)).squaredNorm() * inv);
    }
    return h;
  }

  RbfDef def_;
  Eigen::MatrixXd centres_;
  Eigen::VectorXd w_;
};

class NoObserver final : public DisturbanceObserver {
 public:
  void Reset() override {}
  double Estimate(const ObserverInput&) const override { return 0.0; }
  void Advance(const ObserverInput&, double) override {}
  std::string Name() const override { return "none"; }
};

}  // namespace

std::unique_ptr<DisturbanceObserver> MakeNdo(const NdoDef& def) {
  RequirePositive(def.kappa, "controller.kappa");
  return std::make_unique<Ndo>(def);
}

std::unique_ptr<DisturbanceObserver> MakeRbfObserver(const RbfDef& def) {
  if (def.grid < 1 || def.grid > 15)
    throw ConfigError("controller.rbf_grid", "an integer in [1, 15]");
  RequirePositive(def.width, "controller.rbf_width");
  RequirePositive(def.e1_scale, "controller.rbf_e1_scale");
  RequirePositive(def.e2_scale, "controller.rbf_e2_scale");
  RequireNonNegative(def.gain, "controller.rbf_gain");
  RequireNonNegative(def.leakage, "controller.rbf_leakage");
  return std::make_unique<Rbf>(def);
}

std::unique_ptr<DisturbanceObserver> MakeNoObserver() { return std::make_unique<NoObserver>(); }

const Eigen::VectorXd* RbfWeights(const DisturbanceObserver& observer) {
  const auto* rbf = dynamic_cast<const Rbf*>(&observer);
  return rbf ? &rbf->weights() : nullptr;
}

}  // namespace brakelab
