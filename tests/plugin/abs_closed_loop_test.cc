// ABSMC closed loop on the analytic plant: the Lyapunov function of docs/design.md §3 along a run
// with a known lumped uncertainty D(t).
#include <gtest/gtest.h>

#include <cmath>

#include "brakelab/controller/absmc.h"
#include "brakelab/tests/support/braking_fixture.h"

namespace brakelab {
namespace {

struct LyapunovRun {
  std::vector<double> v, tracking, e1, speed;  // tracking: ½ e1² + ½ s²
};

// Paper gains at 1e-5 s; θ = 0.9 against θ̂(0) = 1; a known D(t) from a 60 N·m, 2 Hz brake-torque
// ripple (D = R T_d'/(J v)) and a +10 % inertia error in the nominal model.
LyapunovRun RunPaperLoop() {
  const double h = 1e-5, theta = 0.9;
  QuarterCarDef car;
  car.disturbance = {0.0, 60.0, 2.0};
  const Road road = testing::PresetRoad("dry_asphalt", theta);
  AnalyticPlant plant(car, road, h);
  AbsmcDef def;
  auto nominal = testing::PresetRoad("dry_asphalt", 1.0);
  def.model.mu = [nominal](double s) { return nominal.TireAt(0).Mu(s); };
  def.model.mu_slope = [nominal](double s) { return nominal.TireAt(0).MuSlope(s); };
  def.model.wheel_inertia_kgm2 = 0.715;
  ControlLoopDef cd;
  cd.physics_step_s = h;
  cd.control_period_s = h;
  ControlLoop loop(MakeAbsmc(def), cd);
  loop.Reset();
  LyapunovRun out;
  for (int k = 0; k < 250000 && plant.State().v_mps > 2.0; ++k) {
    const PlantState s = plant.State();
    BrakeMeasurement m;
    m.t_s = s.t_s;
    m.omega_radps = s.omega_radps;
    m.v_mps = s.v_mps;
    m.slip_ref = 0.1;
    plant.Advance(loop.Advance(m));
    const ControllerDiagnostics d = loop.controller().Diagnostics();
    out.v.push_back(AbsmcLyapunov(def, d, theta));
    out.e1.push_back(d.e1);
    out.tracking.push_back(0.5 * d.e1 * d.e1 + 0.5 * d.s * d.s);
    out.speed.push_back(s.v_mps);
  }
  return out;
}

TEST(AbsmcClosedLoop, LyapunovFunctionIsNonIncreasingAlongTheRun) {
  const LyapunovRun r = RunPaperLoop();
  ASSERT_GT(r.v.size(), 1000u);
  // Tolerance: V' ≤ δ·η|s|/(|s| + η) ≤ δ η (controller/README.md, "Lyapunov"), so V may rise
  // by at most δmax·η·Ts per control period, plus round-off.
  const double tol = 1000.0 * 1.0 * 1e-5 + 1e-9 * r.v.front();
  double worst = -1e300;
  for (size_t k = 1; k < r.v.size(); ++k) worst = std::max(worst, r.v[k] - r.v[k - 1]);
  EXPECT_LE(worst, tol) << "largest rise of V in one period";
  // V falls from 1.33e6 to 1.57e4: its tracking part collapses; what is left is the
  // parameter part θ̃²/(2γ1) + δ̃²/(2γ2), which stops changing once s ≈ 0 (no persistent excitation).
  EXPECT_LT(r.v.back(), 0.02 * r.v.front());
  // UUB, not zero: s ≈ D̃/ρ1 remains, and D ∝ 1/v grows as the car slows (measured 2.3e-9;
  // the largest rise of V in one period: 1.4e-8, against the tolerance of 1e-2).
  EXPECT_LT(r.tracking.back(), 1e-8 * r.tracking.front());
}

TEST(AbsmcClosedLoop, DrivesTheSlipErrorToZero) {
  const LyapunovRun r = RunPaperLoop();
  ASSERT_FALSE(r.e1.empty());
  EXPECT_NEAR(r.e1.front(), -0.1, 1e-3);
  double late = 0.0;
  for (size_t k = r.e1.size() / 2; k < r.e1.size(); ++k) late = std::max(late, std::abs(r.e1[k]));
  EXPECT_LT(late, 1e-4);
}

}  // namespace
}  // namespace brakelab
