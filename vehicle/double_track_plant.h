// Analytic reference of the full vehicle: the double-track (four-wheel) model of docs/design.md
// §9 with its body dynamics, integrated with RK4 (at a fixed step, or over each period in as many
// parts as its stiffness needs: CarStepScheme below), the way AnalyticPlant referees the quarter
// car.
//
// States: CG position (x, y) and heading ψ on the road, CG velocity (vx, vy) and yaw rate r in the
// body frame, and the four wheel spins ω1..4. With the tire forces F_i = (Fbx_i, Fby_i) in the body
// frame at the hubs (x_i, y_i) of DeriveMassProperties and the tires' aligning moments Mz_i:
//   m (vx' − r vy) = Σ Fbx_i     m (vy' + r vx) = Σ Fby_i
//   Iz r' = Σ (x_i Fby_i − y_i Fbx_i + Mz_i)
//   x' = vx cos ψ − vy sin ψ      y' = vx sin ψ + vy cos ψ      ψ' = r
//   J ω_i' = R Fx_i − Tb_f,i + Td_i − Trr_i
// m is the whole car's mass and Iz its whole yaw inertia (chassis + wheels,
// CarMassProperties::total_yaw_inertia_kgm2), so it agrees with the Bullet car built from the same
// CarDef. Each wheel's hub velocity is rotated into its heading (the front wheels steered by δ),
// giving the tire's slip κ = TireSlipRatio(v_x, ωR, κ', floor) and α = TireSlipAngle(v_x, v_y, z,
// floor) (tire/relaxation.h: the kinematic slip at or above the speed floor, blended with
// the relaxed states κ', z = tan α' below it; those are held over each RK4 step and then tracked
// with the step's initial velocities, as the Bullet car does every wheel substep); the surface
// under the wheel's contact point (Road::TireAt(x, y), the road frame being the world frame with
// its origin at the start CG) gives TireModel::Force, rotated back.
//
// Td_i is the drive torque (SetDriveTorque; its reaction pitches the body), Trr_i = f_r Fz_i R the
// rolling resistance, a friction torque like the brake's but with its reaction at the road, and
// the drag D = −½ ρ Cd A |v| (vx, vy) acts at the CG: m (vx' − r vy) = Σ Fbx_i + Dx, likewise y
// (docs/design.md §9, "Driving resistances").
//
// Brake: a friction torque of capacity C = max(0, Tb + T_d(t)) per wheel (T_d the scene's
// [disturbance] ripple, brake_disturbance.h), as AnalyticPlant: C while ω > 0;
// at ω = 0 it holds the wheel with whatever torque up to C is needed (clamp(R Fx, −C, C)), so it
// never spins the wheel backwards; ω is clamped at 0 after each step.
//
// Quasi-static load transfer (docs/design.md §9), from the CG's body-frame acceleration
// a = (Σ Fbx, Σ Fby)/m (the pitch and roll motions themselves are not modelled):
//   Fz_i = Fz_static,i ∓ m a_x h / (2L)          (front −, rear +: braking loads the front)
//                      ∓ χ_axle m a_y h / track  (left −, right +: a left turn loads the right)
// with χ_front = b/L, χ_rear = a/L: the roll stiffness is assumed distributed in proportion to
// the static axle loads, so each axle takes the lateral transfer in that share (vehicle/
// README.md, "Double-track plant"). Those loads balance the weight and the pitch and roll moments
// m a h; where one of them would be negative, SupportWheelLoads (below) lifts that wheel and
// re-balances the other three, and where no distribution with every load ≥ 0 exists (the centre
// of pressure outside the wheels' rectangle: μ h > a in a straight stop, a_y h > g t/2 in a turn)
// the body would pitch or roll over, which this quasi-static model cannot follow: the state then
// reports support_lost and the run ends there as overturned (docs/design.md §9). a depends on
// the forces, which depend on Fz: the default resolves that loop by a fixed-point iteration inside
// every RK4 stage (exact to kLoadTransferTolMps2); kPreviousStep instead uses the accelerations
// left by the previous step (one step of lag, no iteration); tests/core show the trajectories agree
// to 3e-5.
//
// The ledger integrals (tire impulse in the road frame, brake work) are RK4 states, so the
// momentum ledger closes to integrator precision. The plant models forward motion until the
// stop: ω ≥ 0, and vx is assumed positive (κ's floor and relaxation keep it finite near rest).
#ifndef BRAKELAB_VEHICLE_DOUBLE_TRACK_PLANT_H_
#define BRAKELAB_VEHICLE_DOUBLE_TRACK_PLANT_H_

#include <array>
#include <string_view>

#include "brakelab/tire/road.h"
#include "brakelab/vehicle/car_def.h"
#include "brakelab/vehicle/car_plant.h"
#include "brakelab/vehicle/car_state.h"

namespace brakelab {

// The quasi-static wheel loads from the spring split `fz_n` (fl, fr, rl, rr; it may hold negative
// loads): the distribution with the same ΣFz and pitch and roll moments that is nearest to it with
// every load ≥ 0 (equal to it when all are ≥ 0; with one wheel at 0 the other three are then
// statically determinate). `lost` when none exists: the loads are then clipped at 0 and no longer
// balance the body.
struct SupportLoads {
  std::array<double, kCarWheels> fz_n{};
  bool lost = false;
};
SupportLoads SupportWheelLoads(const std::array<double, kCarWheels>& fz_n);

// How the algebraic loop Fz(a) ↔ a(Fz) is closed (see above).
enum class LoadTransferSolve { kFixedPoint, kPreviousStep };

// Convergence bound of the fixed point on |Δa| [m/s²]; about 1e-11 g.
inline constexpr double kLoadTransferTolMps2 = 1e-10;

// How Advance divides its period (sim.analytic_car_step; docs/design.md §9, "Step control in the
// analytic car"). kAdaptive: RK4 over the whole period, in as many equal parts as the fastest mode
// needs at the current state, h |λ|max ≤ kAdaptiveStepBound (the wheel spin's
// Fz μ'(0) R² / (J max(v, v_floor)) grows as the car slows; the body's modes are fixed).
// kFixed: RK4 at the constructor's step every time (the fine reference). kExponential: the
// exponential scheme ETD2RK over the whole period, exact on each wheel spin's linear part, Heun's
// on the rest: two evaluations a period instead of RK4's four, second order (see the .cc), in as
// many parts as h |λ|body ≤ kExponentialStepBound needs.
enum class CarStepScheme { kAdaptive, kFixed, kExponential };
inline constexpr std::array<std::string_view, 3> kCarStepSchemeNames = {"adaptive", "fixed",
                                                                        "exponential"};
constexpr std::string_view CarStepSchemeName(CarStepScheme s) {
  return kCarStepSchemeNames[static_cast<int>(s)];
}
// RK4 is stable for h|λ| up to 2.78 on the negative real axis and 2.83 on the imaginary one; at 1
// its one-step error on the fastest mode is below 1 % and the modes the run resolves (the
// body's, the ABS cycle's) are far slower (docs/design.md §9, "Step control in the analytic car").
inline constexpr double kAdaptiveStepBound = 2.0;
// kExponential is Heun's method on the body's modes: stable for h|λ| ≤ 2 on the real axis, but
// an undamped mode would grow by about (h|λ|)⁴/8 a step (0.8 % at this bound, 1e-4 at the default
// car's h|λ|max = 0.18). The body's modes are damped (the default car's hop at ζ ≈ 0.45), which
// keeps them inside the stability region (docs/design.md §9, "Step control in the analytic
// car"); one part a period on every shipped car.
inline constexpr double kExponentialStepBound = 0.5;
// More parts than this in one period is a stiffness the model cannot have at a sane CarDef.
inline constexpr int kMaxAdaptiveParts = 100000;

class DoubleTrackPlant final : public CarPlant {
 public:
  // step_s: the period of Advance, the RK4 step itself under kFixed (sim.physics_step_s).
  // Validates the CarDef (ConfigError naming the vehicle.* key) and the step. Starts at the origin
  // heading +x at def.initial_speed_mps with every wheel rolling freely (ω = v0/R).
  DoubleTrackPlant(const CarDef& def, Road road, double step_s,
                   LoadTransferSolve solve = LoadTransferSolve::kFixedPoint,
                   CarStepScheme scheme = CarStepScheme::kFixed);

  // One step with each wheel's brake capacity [N·m] and the front road-wheel angle δ [rad, > 0
  // left] held over it. Throws std::runtime_error if the load-transfer fixed point diverges
  // while the support still holds (past it the state reports support_lost instead).
  void Advance(const std::array<double, kCarWheels>& brake_torque_nm, double steer_rad) override;
  void SetDriveTorque(const std::array<double, kCarWheels>& drive_torque_nm) override {
    drive_ = drive_torque_nm;
  }

  CarState State() const override;
  CarLedger Ledger() const override;
  double step_s() const override { return h_; }
  std::string Name() const override { return "analytic"; }
  // Steps taken so far (> the Advance count where the scheme divided a period).
  long steps() const { return steps_; }

 private:
  // y = [x, y, ψ, vx, vy, r, ω1..4, ∫Fx_road dt, ∫Fy_road dt, Σ∫Tb_f ω dt, then from kBody the
  // body: heave δz, pitch θ, roll φ, their rates, each hub's δz_w and its rate] (the body states
  // stay 0 under LoadTransfer::kQuasiStatic).
  static constexpr int kBody = 13;
  static constexpr int kStates = kBody + 6 + 2 * kCarWheels;
  using Y = std::array<double, kStates>;
  struct Accel {
    double x = 0.0, y = 0.0;  // CG acceleration in the body frame [m/s²]
  };
  // Every wheel's slip, load and force at one state.
  struct Eval {
    struct Wheel {
      double steer_rad = 0.0;
      double steer_cos = 1.0, steer_sin = 0.0;
      double vx_mps = 0.0, vy_mps = 0.0;  // hub velocity in the wheel's heading frame
      double contact_x_m = 0.0, contact_y_m = 0.0;
      double omega_radps = 0.0;
      const TireModel* tire = nullptr;
      TireSlip slip;       // κ, α and (once solved) Fz
      TireForce force;     // heading frame, braking-positive Fx
      double fbx_n = 0.0;  // the force in the body frame
      double fby_n = 0.0;
    };
    std::array<Wheel, kCarWheels> wheels;
    double cos_psi = 1.0, sin_psi = 0.0;  // of the state's heading
    double fx_body_n = 0.0, fy_body_n = 0.0, mz_nm = 0.0;
    double drag_x_n = 0.0, drag_y_n = 0.0;  // the aerodynamic drag, body frame
    Accel accel;                // (fx_body, fy_body)/m: the tires' share, which moves the loads
    bool support_lost = false;  // SupportWheelLoads found no distribution with every Fz ≥ 0
    std::array<double, kCarWheels> spring_n{};  // LoadTransfer::kDynamic: suspension forces
  };

  // Tire forces at state y: with solve_ kFixedPoint iterated from `guess` to the load-transfer
  // fixed point, with kPreviousStep evaluated at `guess` once.
  Eval Evaluate(const Y& y, Accel guess) const;
  void Evaluate(const Y& y, Accel guess, Eval& out) const;  // into `out`, with no copy
  Y Derivative(const Eval& e, const Y& y, double t_s) const;
  void Step(double step_s);  // one RK4 step of the whole state
  // kExponential: one ETD2RK step of the whole state (see the .cc).
  void StepExponential(double step_s);
  // Either step's start: the heading reference set, last_ the start state's evaluation (the
  // previous end's when it still holds), returned.
  const Eval& BeginStep();
  // Either step's end, with last_ still its start's evaluation: ω clamped, the relaxation
  // states tracked, the end state evaluated (warm: the load-transfer guess it leaves).
  void EndStep(double step_s, Accel warm);
  // Each wheel spin's own rate ∂ω'/∂ω [1/s, ≤ 0] at the evaluation (see the .cc).
  std::array<double, kCarWheels> WheelSpinRates(const Eval& e) const;
  // cos ψ and sin ψ from those of the reference heading psi0_ (see the .cc).
  void HeadingTrig(double psi, double& c, double& s) const;
  void SetHeadingReference(double psi);
  int PartsFor(const Eval& e) const;  // kAdaptive: the parts this period needs (see above)

  CarDef def_;
  CarMassProperties mp_;
  Road road_;
  double h_;
  LoadTransferSolve solve_;
  CarStepScheme scheme_;
  double front_roll_share_;  // χ_front = b/L (see above)
  double t_ = 0.0;
  double steer_ = 0.0;
  double steer_cos_ = 1.0, steer_sin_ = 0.0;             // of steer_, once per Advance
  double psi0_ = 0.0, cos_psi0_ = 1.0, sin_psi0_ = 0.0;  // HeadingTrig's reference
  std::array<double, kCarWheels> tb_{};
  std::array<double, kCarWheels> drive_{};  // SetDriveTorque's, held until set again
  double drag_factor_kgpm_ = 0.0;           // ½ ρ Cd A
  Accel accel_;  // kFixedPoint: warm start; kPreviousStep: the loads' acceleration
  Y y_{};
  std::array<SlipRelaxation, kCarWheels> relax_;  // κ', z per wheel
  // LoadTransfer::kDynamic: each corner's mount relative to the sprung CG (x forward, y left), its
  // spring's preload and its tire's static deflection.
  struct Body {
    double x_m = 0.0, y_m = 0.0, preload_n = 0.0, static_deflection_m = 0.0;
  };
  std::array<Body, kCarWheels> body_{};
  double sprung_mass_kg_ = 0.0, sprung_cg_height_m_ = 0.0;
  // The step controls' rates: the steepest μ'(0) on the road, and the wheel hop's |λ| (fixed).
  double mu_slope_max_ = 0.0, body_rate_max_ = 0.0;
  long steps_ = 0;
  // The evaluation at the end of the last step, with the inputs it was made with: State() reads
  // it, and the next step starts from it when its inputs are the same (Evaluate is a pure
  // function of them), so a step costs four evaluations, not five.
  // last_ is Evaluate(y_, accel_) at the current δ and relaxation states.
  bool CacheHolds() const {
    return last_valid_ && last_guess_.x == accel_.x && last_guess_.y == accel_.y;
  }
  Eval last_;
  Eval stage_;  // Step's scratch for the inner stages
  Accel last_guess_;
  bool last_valid_ = false;
};

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_DOUBLE_TRACK_PLANT_H_
