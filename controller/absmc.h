// Adaptive backstepping sliding-mode slip controller (Adıgüzel & Mumcu 2021), with the sign
// corrections of docs/design.md §3, a pluggable lumped-uncertainty observer (NDO, RBF, none),
// adaptive θ̂ (paper eq. 34) and a bounded δ̂. Derivation and parameter table: controller/README.md.
//
//   e1 = λ − λd,  φ = −k1 e1,  e2 = x2 − φ − λd',  s = k2 e1 + e2,  e1' = e2 − k1 e1
//   u  = (1/G) [ −(k1 + k2) e1' − F θ̂ − D̂ + λd'' − ρ1 s − (ρ2 + δ̂) g(s) ],  g(s) = s/(|s| + η)
//   θ̂' = γ1 s F  (projected onto [θmin, θmax])     δ̂' = γ2 s g(s)  (projected onto [0, δmax])
//   Tb ← clamp(Tb + u Ts, 0, Tmax)                  (u = Tb' is integrated by the controller)
#ifndef BRAKELAB_CONTROLLER_ABSMC_H_
#define BRAKELAB_CONTROLLER_ABSMC_H_

#include <memory>
#include <string>

#include "brakelab/controller/brake_controller.h"
#include "brakelab/controller/disturbance_observer.h"
#include "brakelab/controller/nominal_model.h"

namespace brakelab {

enum class ObserverType { kNdo, kRbf, kNone };

struct AbsmcDef {
  double k1 = 11000.0;                       // controller.k1 [1/s]      paper Table/§4 values
  double k2 = 5000.0;                        // controller.k2 [1/s]
  double rho1 = 35.0;                        // controller.rho1 [1/s]
  double rho2 = 1.0;                         // controller.rho2 [1/s²]   (not given by the paper)
  double eta = 1.0;                          // controller.eta  [1/s]    (not given by the paper)
  double gamma1 = 0.01;                      // controller.gamma1
  double gamma2 = 10.0;                      // controller.gamma2
  double theta0 = 1.0;                       // controller.theta0: θ̂(0)
  double theta_min = 0.05, theta_max = 2.0;  // controller.theta_min/max: projection of θ̂
  double delta_max = 1000.0;                 // controller.delta_max: projection of δ̂ [1/s²]
  double slip_rate_filter_s = 0.0;  // controller.slip_rate_filter_s (slip_rate_estimator.h)
  // controller.hold_speed_mps: below this v̂ the ECU stops regulating and holds its last torque
  // (u = 0, adaptation frozen); 0: never. A tone wheel's edges thin out as v falls (57 ms apart
  // at 0.76 m/s on 48 teeth) while the slip dynamics' gain rises as 1/v (controller/README.md,
  // "ECU tuning with the tone-wheel sensors").
  double hold_speed_mps = 0.0;
  ObserverType observer = ObserverType::kNdo;
  NdoDef ndo;
  RbfDef rbf;
  NominalModel model;
  double max_torque_nm = 3000.0;  // the controller's own integrator saturates here
};

void ValidateAbsmcDef(const AbsmcDef& def);  // throws ConfigError
const char* ObserverName(ObserverType type);

// Name(): "absmc_ndo", "absmc_rbf" or "absmc_none".
std::unique_ptr<BrakeController> MakeAbsmc(const AbsmcDef& def);

// V = ½ e1² + ½ s² + θ̃²/(2γ1) + δ̃²/(2γ2), with θ̃ = θ − θ̂ and δ̃ = δmax − δ̂ (docs/design.md §3;
// δmax plays the role of the unknown bound δ ≥ |D̃|). For tests: it needs the true θ.
double AbsmcLyapunov(const AbsmcDef& def, const ControllerDiagnostics& d, double theta_true);

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_ABSMC_H_
