// The Plant seam: one physics step at a time, with the brake torque held over the step.
// Implemented by AnalyticPlant (paper eqs. 1–7, RK4) and BulletPlant (plugin/).
#ifndef BRAKELAB_VEHICLE_PLANT_H_
#define BRAKELAB_VEHICLE_PLANT_H_

#include <memory>
#include <string>

namespace brakelab {

// State after the last step. Sign conventions (docs/design.md §2): x forward, v > 0 forward, ω > 0
// rolling forward, Fx > 0 is the braking force (it decelerates the vehicle and spins the wheel up).
struct PlantState {
  double t_s = 0.0;
  double theta = 1.0;              // true friction scale of the surface under the wheel
  double optimal_slip = 0.0;       // λ* of the surface under the wheel (oracle reference)
  double x_m = 0.0;                // distance travelled since brake onset
  double v_mps = 0.0;              // vehicle speed (centre-of-mass velocity)
  double omega_radps = 0.0;        // wheel spin rate
  double rolling_speed_mps = 0.0;  // ωR: circumferential speed of the wheel
  double slip = 0.0;               // the tire's braking slip λ (tire/relaxation.h TireSlipRatio)
  double mu = 0.0;                 // μ(λ) on the surface under the wheel, θ included
  double fx_n = 0.0;               // tire longitudinal force Fx = Fz μ
  double fz_n = 0.0;               // normal load (Bullet: from the contact solver)
  double brake_torque_nm = 0.0;    // brake torque capacity held over the last step
};

// Running totals for the physics-consistency tests (impulse and energy ledgers).
struct PlantLedger {
  double tire_impulse_ns = 0.0;  // ∫ Fx dt
  double brake_work_j = 0.0;     // ∫ Tb_applied ω dt  (Tb_applied: torque the brake delivered)
  double slip_work_j = 0.0;      // ∫ Fx (v_hub − ωR) dt  (dissipated in the contact patch)
  double mechanical_energy_j = 0.0;  // kinetic (translation + spin) plus potential, now
  double momentum_nsx = 0.0;         // total x momentum, now
};

class Plant {
 public:
  virtual ~Plant() = default;
  // Advances one physics step of step_s() with the brake torque capacity held.
  virtual void Advance(double brake_torque_nm) = 0;
  virtual PlantState State() const = 0;
  virtual PlantLedger Ledger() const = 0;
  virtual double step_s() const = 0;
  virtual std::string Name() const = 0;  // "analytic" or "bullet"
};

// A plant stepped `substeps` times per Advance with the brake held: the analytic reference at the
// quarter car's wheel substep (sim.wheel_substeps), seen by the run loop at the Bullet step.
class SubsteppedPlant final : public Plant {
 public:
  SubsteppedPlant(std::unique_ptr<Plant> inner, int substeps)
      : inner_(std::move(inner)), substeps_(substeps) {}
  void Advance(double brake_torque_nm) override {
    for (int i = 0; i < substeps_; ++i) inner_->Advance(brake_torque_nm);
  }
  PlantState State() const override { return inner_->State(); }
  PlantLedger Ledger() const override { return inner_->Ledger(); }
  double step_s() const override { return inner_->step_s() * substeps_; }
  std::string Name() const override { return inner_->Name(); }

 private:
  std::unique_ptr<Plant> inner_;
  int substeps_;
};

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_PLANT_H_
