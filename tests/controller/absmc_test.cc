#include "brakelab/controller/absmc.h"

#include <gtest/gtest.h>

#include <algorithm>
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
// last one: what the first commanded (an ideal brake), and 300 N·m less or more (a brake that
// lags its command, or one the ECU re-applied above it). The second continues from at most
// kMaxCommandLeadNm away from its brake's torque, so the two commands differ by
// 300 − kMaxCommandLeadNm: neither winds up away from its brake.
template <typename Make>
void ExpectsTheCommandToStayWithinReachOfTheDeliveredTorque(Make make) {
  for (const double offset_nm : {-300.0, 300.0}) {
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
    m.brake_torque_nm = last + offset_nm;
    const double lagged_next = lagged->Compute(m, kTs);
    ASSERT_LT(std::max(ideal_next, lagged_next), 3000.0);  // inside the saturation
    EXPECT_NEAR(lagged_next - ideal_next, offset_nm - std::copysign(kMaxCommandLeadNm, offset_nm),
                1e-9)
        << offset_nm;
  }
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
