// Axle and yaw strategies of a 4-wheel ABS (docs/design.md §10; controller/README.md, "Axle
// strategies"): how the four wheels' ABS torques are combined before they reach the brakes.
//   individual           each wheel its own loop (the shortest stop, the largest yaw on split-μ)
//   select_low_rear      both rear wheels get the lower of the two rear torques, so the rear
//                        axle never brakes one side harder than the other (no rear yaw moment,
//                        the rear keeps its side force)
//   modified_individual  select-low rear, and on the front axle a yaw-moment build-up limiter:
//                        the high side's torque may exceed the low side's by at most
//                        ΔT(t) = min(ΔT0 + r t, ΔTmax) (t from brake onset): the yaw moment
//                        rises at a rate a driver can counter-steer, and stays below what the
//                        rear axle's side force can hold with the steering straight
//                        (docs/design.md §10, "Why the car spins").
// Wheels are indexed front-left, front-right, rear-left, rear-right (vehicle/car_def.h).
#ifndef BRAKELAB_CONTROLLER_AXLE_STRATEGY_H_
#define BRAKELAB_CONTROLLER_AXLE_STRATEGY_H_

#include <array>
#include <string>
#include <vector>

namespace brakelab {

enum class AxleStrategyType { kIndividual, kSelectLowRear, kModifiedIndividual };

struct AxleStrategyDef {
  AxleStrategyType type = AxleStrategyType::kIndividual;  // abs.strategy
  // modified_individual: ΔT0 [N·m], r [N·m/s] and the cap ΔTmax [N·m] of the front left/right
  // difference limit. Defaults: 200 N·m at once (a fifth of a dry front wheel's ABS torque at
  // 100 km/h, 1.9 kN·m), rising at 1500 N·m/s to the cap, chosen from the split-μ measurement
  // (scenes/README.md, "Split-μ"; controller/README.md, "Axle strategies").
  double yaw_limit_initial_nm = 200.0;  // abs.yaw_limit_initial_nm
  double yaw_limit_rate_nmps = 1500.0;  // abs.yaw_limit_rate_nmps
  double yaw_limit_max_nm = 300.0;      // abs.yaw_limit_max_nm: ≥ yaw_limit_initial_nm
};

void ValidateAxleStrategyDef(const AxleStrategyDef& def);  // throws ConfigError
const std::vector<std::string>& AxleStrategyNames();       // in enum order
std::string AxleStrategyName(AxleStrategyType type);

// modified_individual's front difference limit ΔT(t) = min(ΔT0 + r max(t, 0), ΔTmax) [N·m].
double FrontDifferenceLimitNm(const AxleStrategyDef& def, double t_s);

// The brake torques the strategy lets through at time t_s after brake onset, from the four
// wheels' own ABS commands. Pure: the same inputs give the same outputs.
std::array<double, 4> ApplyAxleStrategy(const AxleStrategyDef& def,
                                        const std::array<double, 4>& wheel_torque_nm, double t_s);

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_AXLE_STRATEGY_H_
