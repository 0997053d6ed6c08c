// Analytic reference plant: paper eqs. 1–7, integrated with fixed-step RK4 (docs/design.md §2).
//   J ω' = R Fx − Tb_f     m v' = −Fx     x' = v     Fx = Fz μ(λt),  Fz = m g (flat road)
// λt is the tire's slip (tire/relaxation.h TireSlipRatio): the kinematic slip at or above
// the speed floor, blended with the relaxed slip κ' (σκ κ̇' + |v| κ' = v − ωR) below it. κ' is
// held over each RK4 step and then advanced by its exact solution with the step's initial v and
// ω, the update the Bullet wheel uses every substep (docs/design.md §9).
// Brake semantics match the Bullet plant: Tb_f is a friction torque of capacity
// C = max(0, Tb + T_d(t)) (T_d: the brake-torque ripple). While ω > 0 it is C; at
// ω = 0 it holds the wheel with whatever torque up to C is needed, so it never spins the wheel
// backwards. The RK4 stage derivatives use that rule, and ω is clamped at 0 after each step.
// The ledger integrals (impulse, brake and slip work) are part of the RK4 state, so their error is
// that of the integrator, not of a separate quadrature.
#ifndef BRAKELAB_VEHICLE_ANALYTIC_PLANT_H_
#define BRAKELAB_VEHICLE_ANALYTIC_PLANT_H_

#include <array>

#include "brakelab/tire/road.h"
#include "brakelab/vehicle/plant.h"
#include "brakelab/vehicle/quarter_car_def.h"

namespace brakelab {

class AnalyticPlant final : public Plant {
 public:
  // step_s: the RK4 step (sim.physics_step_s, default 1e-4 s).
  AnalyticPlant(const QuarterCarDef& def, Road road, double step_s);

  void Advance(double brake_torque_nm) override;
  PlantState State() const override;
  PlantLedger Ledger() const override;
  double step_s() const override { return h_; }
  std::string Name() const override { return "analytic"; }

 private:
  // y = [x, v, ω, ∫Fx, ∫Tb_f ω, ∫Fx(v−ωR)]
  using Y = std::array<double, 6>;
  Y Derivative(const Y& y, double t_s, double tb_nm) const;
  double TireSlip(double v_mps, double omega_radps) const;

  QuarterCarDef def_;
  Road road_;
  double h_;
  double t_ = 0.0;
  double tb_ = 0.0;
  Y y_{};
  SlipRelaxation relax_;  // κ' (the lateral state is unused: the quarter car has no α)
};

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_ANALYTIC_PLANT_H_
