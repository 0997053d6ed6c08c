#include "brakelab/controller/absmc.h"

#include <gtest/gtest.h>

#include <cmath>

#include "brakelab/controller/baselines.h"

namespace brakelab {
namespace {

constexpr double kTs = 1e-3;

BrakeMeasurement Wheel(double slip, double delivered_nm) {
  BrakeMeasurement m;
  m.v_mps = 20.0;
  m.omega_radps = (1.0 - slip) * 20.0 / 0.33;
  m.slip_ref = 0.1;
  m.brake_torque_nm = delivered_nm;
  return m;
}

// Two controllers given the same measurements but for the torque the brake delivers at the
// last one: what the first commanded (an ideal brake), and 300 N·m less (a brake that lags its
// command). The second continues from at most kMaxCommandLeadNm above its brake's torque, so its
// command is 300 − kMaxCommandLeadNm below the first's: it does not wind up away from its brake.
template <typename Make>
void ExpectsTheCommandToStayWithinReachOfTheDeliveredTorque(Make make) {
  auto ideal = make(), lagged = make();
  ideal->Reset();
  lagged->Reset();
  double last = 0.0;
  int k = 0;
  for (; k < 1000 && last < 600.0; ++k) {
    BrakeMeasurement m = Wheel(0.05, last);  // below the reference: the command rises
    m.t_s = k * kTs;
    last = ideal->Compute(m, kTs);
    lagged->Compute(m, kTs);
  }
  ASSERT_GE(last, 600.0);
  BrakeMeasurement m = Wheel(0.05, last);
  m.t_s = k * kTs;
  const double ideal_next = ideal->Compute(m, kTs);
  m.brake_torque_nm = last - 300.0;
  const double lagged_next = lagged->Compute(m, kTs);
  ASSERT_LT(ideal_next, 3000.0);  // inside the saturation
  EXPECT_NEAR(ideal_next - lagged_next, 300.0 - kMaxCommandLeadNm, 1e-9);
}

TEST(Absmc, KeepsItsCommandWithinReachOfTheTorqueTheBrakeDelivers) {
  AbsmcDef def;
  // Burckhardt's dry asphalt as the nominal curve: μ = c1 (1 − e^(−c2 λ)) − c3 λ.
  def.model.mu = [](double s) { return 1.2801 * (1.0 - std::exp(-23.99 * s)) - 0.52 * s; };
  def.model.mu_slope = [](double s) { return 1.2801 * 23.99 * std::exp(-23.99 * s) - 0.52; };
  ExpectsTheCommandToStayWithinReachOfTheDeliveredTorque([def] { return MakeAbsmc(def); });
}

TEST(BangBang, KeepsItsCommandWithinReachOfTheTorqueTheBrakeDelivers) {
  ExpectsTheCommandToStayWithinReachOfTheDeliveredTorque(
      [] { return MakeBangBang(BangBangDef{}); });
}

}  // namespace
}  // namespace brakelab
