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
  // modified_individual yields to the driver (docs/design.md §10, "Yielding to the driver").
  // Past ΔTmax the limit keeps rising at abs.yaw_yield_rate_nmps while the driver counter-steers
  // (the front wheels turned at least abs.yaw_yield_steer_deg against the brakes' yaw moment)
  // with the yaw rate within abs.yaw_yield_threshold_degps. It holds while the counter-steer
  // goes on up to twice that yaw rate, and otherwise falls back at that rate, never below ΔTmax.
  // It never rises past the largest front difference the ABS has asked for. Fully yielded it is
  // select_low_rear. The rear stays select-low: a rear axle yielding the same way spins the car
  // on wet-asphalt/snow splits. A driver who holds the steering straight never counter-steers,
  // and keeps the fixed cap. A steer into a turn against the outer wheels' moment reads as a
  // counter-steer too; the yaw-rate threshold keeps the limit shut in all but wide turns. A rate
  // of 0: no yield.
  double yaw_yield_rate_nmps = 10000.0;
  double yaw_yield_threshold_degps = 10.0;
  double yaw_yield_steer_deg = 0.05;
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

// The strategy over a stop, for the yielding limit (the others are ApplyAxleStrategy, which it
// returns bit for bit when abs.yaw_yield_rate_nmps is 0).
class AxleStrategy {
 public:
  explicit AxleStrategy(const AxleStrategyDef& def);  // validates
  void Reset();                                       // at brake onset
  // The torques let through at t_s after onset, with the yaw rate r [rad/s] and the front
  // road-wheel angle δ [rad] now; the limits then advance over dt_s.
  std::array<double, 4> Apply(const std::array<double, 4>& wheel_torque_nm, double t_s,
                              double yaw_rate_radps, double steer_rad, double dt_s);
  double yield_nm() const { return yield_nm_; }  // how far the limits stand above their caps

 private:
  AxleStrategyDef def_;
  double yield_nm_ = 0.0;
  double asked_nm_ = 0.0;  // the largest front difference the ABS has asked for since Reset
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_AXLE_STRATEGY_H_
