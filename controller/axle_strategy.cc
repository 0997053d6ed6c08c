#include "brakelab/controller/axle_strategy.h"

#include <algorithm>

#include "brakelab/common/config_error.h"

namespace brakelab {

void ValidateAxleStrategyDef(const AxleStrategyDef& def) {
  RequireNonNegative(def.yaw_limit_initial_nm, "abs.yaw_limit_initial_nm");
  RequireNonNegative(def.yaw_limit_rate_nmps, "abs.yaw_limit_rate_nmps");
  RequireNonNegative(def.yaw_limit_max_nm, "abs.yaw_limit_max_nm");
  if (!(def.yaw_limit_max_nm >= def.yaw_limit_initial_nm)) {
    throw ConfigError("abs.yaw_limit_max_nm", "a number >= abs.yaw_limit_initial_nm");
  }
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

}  // namespace brakelab
