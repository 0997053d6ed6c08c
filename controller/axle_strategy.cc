#include "brakelab/controller/axle_strategy.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "brakelab/common/config_error.h"

namespace brakelab {

void ValidateAxleStrategyDef(const AxleStrategyDef& def) {
  RequireNonNegative(def.yaw_limit_initial_nm, "abs.yaw_limit_initial_nm");
  RequireNonNegative(def.yaw_limit_rate_nmps, "abs.yaw_limit_rate_nmps");
  RequireNonNegative(def.yaw_limit_max_nm, "abs.yaw_limit_max_nm");
  if (!(def.yaw_limit_max_nm >= def.yaw_limit_initial_nm)) {
    throw ConfigError("abs.yaw_limit_max_nm", "a number >= abs.yaw_limit_initial_nm");
  }
  RequireNonNegative(def.yaw_yield_rate_nmps, "abs.yaw_yield_rate_nmps");
  RequirePositive(def.yaw_yield_threshold_degps, "abs.yaw_yield_threshold_degps");
  RequireNonNegative(def.yaw_yield_steer_deg, "abs.yaw_yield_steer_deg");
}

double FrontDifferenceLimitNm(const AxleStrategyDef& def, double t_s) {
  return std::min(def.yaw_limit_initial_nm + def.yaw_limit_rate_nmps * std::max(t_s, 0.0),
                  def.yaw_limit_max_nm);
}

const std::vector<std::string>& AxleStrategyNames() {
  static const std::vector<std::string> names = {"individual", "select_low_rear",
                                                 "modified_individual"};
  return names;
}

std::string AxleStrategyName(AxleStrategyType type) {
  return AxleStrategyNames()[static_cast<size_t>(type)];
}

std::array<double, 4> ApplyAxleStrategy(const AxleStrategyDef& def, const std::array<double, 4>& tb,
                                        double t_s) {
  std::array<double, 4> out = tb;
  if (def.type == AxleStrategyType::kIndividual) return out;
  // Select-low on the rear axle (indices 2, 3).
  out[2] = out[3] = std::min(tb[2], tb[3]);
  if (def.type == AxleStrategyType::kModifiedIndividual) {
    // The front axle's high side may lead the low side by at most min(ΔT0 + r t, ΔTmax): the
    // cap keeps the yaw moment within the rear axle's side force (docs/design.md §10).
    const double limit = FrontDifferenceLimitNm(def, t_s);
    const double low = std::min(tb[0], tb[1]);
    for (int i = 0; i < 2; ++i) out[i] = std::min(tb[i], low + limit);
  }
  return out;
}

AxleStrategy::AxleStrategy(const AxleStrategyDef& def)
    : def_((ValidateAxleStrategyDef(def), def)) {}

void AxleStrategy::Reset() { yield_nm_ = asked_nm_ = 0.0; }

std::array<double, 4> AxleStrategy::Apply(const std::array<double, 4>& tb, double t_s,
                                          double yaw_rate_radps, double steer_rad, double dt_s) {
  if (def_.type != AxleStrategyType::kModifiedIndividual || def_.yaw_yield_rate_nmps == 0.0) {
    return ApplyAxleStrategy(def_, tb, t_s);
  }
  std::array<double, 4> out = tb;
  asked_nm_ = std::max(asked_nm_, std::abs(tb[0] - tb[1]));
  const double front = FrontDifferenceLimitNm(def_, t_s) + yield_nm_;
  const double low_front = std::min(tb[0], tb[1]);
  out[2] = out[3] = std::min(tb[2], tb[3]);  // the rear stays select-low: it keeps its side force
  for (int i = 0; i < 2; ++i) out[i] = std::min(tb[i], low_front + front);
  // The yield grows only once the build-up has reached its cap: until then the yaw moment is
  // still the limiter's to shape.
  if (FrontDifferenceLimitNm(def_, t_s) >= def_.yaw_limit_max_nm) {
    constexpr double kDeg = std::numbers::pi / 180.0;
    // The brakes' yaw moment turns the car toward the side braking harder (left: > 0); the
    // driver counter-steers the other way.
    const double moment_sign = (out[0] + out[2]) - (out[1] + out[3]);
    const bool counter =
        steer_rad * moment_sign < 0.0 && std::abs(steer_rad) >= def_.yaw_yield_steer_deg * kDeg;
    // Within the threshold the limit opens; up to twice it, it holds (the counter-steer is still
    // catching the yaw); beyond, or without a counter-steer, it closes.
    const double r = std::abs(yaw_rate_radps), th = def_.yaw_yield_threshold_degps * kDeg;
    const double step = def_.yaw_yield_rate_nmps * dt_s;
    if (counter && r <= th) {
      // Never beyond the largest difference the ABS has asked for in this stop: a limit above it
      // binds nothing, and would take as long to close again.
      yield_nm_ = std::min(yield_nm_ + step,
                           std::max(yield_nm_, asked_nm_ - FrontDifferenceLimitNm(def_, t_s)));
    } else if (!counter || r > 2.0 * th) {
      yield_nm_ = std::max(0.0, yield_nm_ - step);
    }
  }
  return out;
}

}  // namespace brakelab
