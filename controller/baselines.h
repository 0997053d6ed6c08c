// Baseline slip controllers a user compares an ABS against.
#ifndef BRAKELAB_CONTROLLER_BASELINES_H_
#define BRAKELAB_CONTROLLER_BASELINES_H_

#include <memory>

#include "brakelab/controller/brake_controller.h"
#include "brakelab/controller/slip.h"

namespace brakelab {

// Bang-bang, as in the classic MathWorks ABS example: a slip-threshold switch
// σ = sign(λd − λ) drives a first-order hydraulic lag r' = (σ·rate − r)/τ, whose output is the
// torque rate:  Tb' = r,  Tb ∈ [0, Tmax]. It cycles around λd by construction.
struct BangBangDef {
  double rate_nmps = 2.0e4;  // controller.bang_bang.rate_nmps: pressure build/release rate
  double lag_s = 0.01;       // controller.bang_bang.lag_s: hydraulic lag τ
  double wheel_radius_m = 0.33;
  double slip_speed_floor_mps = kDefaultSlipSpeedFloorMps;
  double max_torque_nm = 3000.0;
};
std::unique_ptr<BrakeController> MakeBangBang(const BangBangDef& def);

// Slip PID with anti-windup:  e = λd − λ,
//   Tb = clamp(Kp e + I − Kd x2, 0, Tmax),   I' = Ki e, frozen while the output is saturated in
//   the direction e pushes it (conditional integration), x2 the filtered slip rate.
struct PidDef {
  double kp = 8000.0;                 // controller.pid.kp [N·m]
  double ki = 2.0e5;                  // controller.pid.ki [N·m/s]
  double kd = 0.0;                    // controller.pid.kd [N·m·s]
  double slip_rate_filter_s = 0.005;  // controller.pid.slip_rate_filter_s
  double wheel_radius_m = 0.33;
  double slip_speed_floor_mps = kDefaultSlipSpeedFloorMps;
  double max_torque_nm = 3000.0;
};
std::unique_ptr<BrakeController> MakePid(const PidDef& def);

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_BASELINES_H_
