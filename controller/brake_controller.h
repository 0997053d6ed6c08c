// The BrakeController seam (docs/design.md §3, Chrono::Vehicle style: inputs first, then compute).
// Every brake input, from a constant torque to the ABS controllers, implements this interface.
// A controller sees measurements only: never θ, the lumped uncertainty D, or plant internals.
#ifndef BRAKELAB_CONTROLLER_BRAKE_CONTROLLER_H_
#define BRAKELAB_CONTROLLER_BRAKE_CONTROLLER_H_

#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

namespace brakelab {

// What a wheel's sensors report at one control instant. SI units throughout.
struct BrakeMeasurement {
  double t_s = 0.0;              // time since brake onset
  double omega_radps = 0.0;      // wheel angular speed (wheel-speed sensor)
  double v_mps = 0.0;            // vehicle longitudinal speed (reference-speed estimate)
  double brake_torque_nm = 0.0;  // the torque the brake actuator delivers now (own output)
  double slip_ref = 0.0;         // reference slip λd at t (slip_reference.h)
  double slip_ref_rate = 0.0;    // λd'
  double slip_ref_accel = 0.0;   // λd''
  // 1 while the ECU holds this wheel's brake (a speed-estimator release, then its re-apply,
  // control_loop.h): the controller is paused and its command unused; else 0.
  double held = 0.0;
};

// Internal signals of a model-based controller, for traces, figures and the Lyapunov test.
// `valid` is false for controllers without them.
struct ControllerDiagnostics {
  bool valid = false;
  double slip = 0.0;       // λ as the controller measured it
  double slip_rate = 0.0;  // x2 estimate
  double e1 = 0.0, e2 = 0.0,
         s = 0.0;           // backstepping errors and sliding variable (docs/design.md §3)
  double f = 0.0, g = 0.0;  // nominal F(x) and G(x) of λ'' = Fθ + Gu + D
  double u = 0.0;           // Tb' applied over the last period (after saturation) [N·m/s]
  double theta_hat = 0.0, delta_hat = 0.0, d_hat = 0.0;
};

// The signals' names, the one list a controller from outside names them by (a C plug-in's
// diagnostics, controller/controller_plugin.h; a Python controller's, python/README.md).
struct DiagnosticSignal {
  const char* name;
  double ControllerDiagnostics::*member;
};
inline constexpr DiagnosticSignal kDiagnosticSignals[] = {
    {"slip", &ControllerDiagnostics::slip},
    {"slip_rate", &ControllerDiagnostics::slip_rate},
    {"e1", &ControllerDiagnostics::e1},
    {"e2", &ControllerDiagnostics::e2},
    {"s", &ControllerDiagnostics::s},
    {"f", &ControllerDiagnostics::f},
    {"g", &ControllerDiagnostics::g},
    {"u", &ControllerDiagnostics::u},
    {"theta_hat", &ControllerDiagnostics::theta_hat},
    {"delta_hat", &ControllerDiagnostics::delta_hat},
    {"d_hat", &ControllerDiagnostics::d_hat},
};

// Commands a controller returned that are not a brake torque: not finite, negative, or above the
// brake's maximum. Only a C plug-in can return one; the host holds the previous command in their
// place (controller/README.md, "C plug-ins": the rule).
struct RejectedOutputs {
  long count = 0;
  double first_t_s = std::numeric_limits<double>::quiet_NaN();    // time of the first
  double first_value = std::numeric_limits<double>::quiet_NaN();  // what it returned
};

// The hydraulic modulator's valve modes (controller/hydraulic_modulator.h), as the trace's
// `valve` column spells them: build (inlet open, outlet closed), hold (both closed), dump (outlet
// open, inlet closed).
enum class ValveMode : int { kDump = -1, kHold = 0, kBuild = 1 };

// Anti-windup for the controllers that integrate a torque rate (ABSMC's Tb' = u, bang-bang's
// ramp): the command they continue from is their last one, but never more than kMaxCommandLeadNm
// from the torque the brake delivers. On an ideal torque brake the two are the same number. A
// brake that lags its command (a hydraulic caliper, 3 ms late and rate-limited) would otherwise
// let the command run hundreds of N·m ahead of it, and the wheel lock before the command came
// back; continuing from the delivered torque itself would stall a small rate inside the pressure
// controller's band (±1 bar, 25 N·m at the defaults), which answers a demand that close with a
// hold.
inline constexpr double kMaxCommandLeadNm = 50.0;
inline double IntegrationBaseNm(double last_command_nm, double delivered_nm) {
  return std::clamp(last_command_nm, delivered_nm - kMaxCommandLeadNm,
                    delivered_nm + kMaxCommandLeadNm);
}

class BrakeController {
 public:
  virtual ~BrakeController() = default;

  // Returns the controller to its initial state. Called once before a run.
  virtual void Reset() = 0;

  // Returns the commanded brake torque [N·m] for this control period. `period_s` is the control
  // period (zero-order hold): the command is held until the next call.
  virtual double Compute(const BrakeMeasurement& m, double period_s) = 0;

  // Short name used in summaries and tables, e.g. "constant".
  virtual std::string Name() const = 0;

  // Signals from the last Compute (see ControllerDiagnostics).
  virtual ControllerDiagnostics Diagnostics() const { return {}; }
  // Whether this is an ABS, on which the ECU's own functions act (the speed estimator's
  // re-anchoring releases, speed_estimator.h): false for the open-loop brake inputs (constant,
  // ramp, lock), the no-ABS baselines, whose wheels the ECU leaves alone.
  virtual bool IsAbs() const { return true; }
  // A controller that drives the hydraulic modulator's valves itself returns, after each
  // Compute, the mode to hold until its next Compute; on a hydraulic brake (brake.type =
  // "hydraulic") the loop then bypasses the pressure controller, and the torque Compute returned
  // is used only on a torque brake. nullopt (the default): the command is a torque.
  virtual std::optional<ValveMode> Valves() const { return std::nullopt; }
  // Commands rejected so far in this run (see RejectedOutputs); none for a built-in controller.
  virtual RejectedOutputs Rejected() const { return {}; }
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_BRAKE_CONTROLLER_H_
