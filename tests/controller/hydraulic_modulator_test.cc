#include "brakelab/controller/hydraulic_modulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

constexpr double kH = 1e-4;

HydraulicDef StepPedal() {
  HydraulicDef d;
  d.pedal_rate_pa_per_s = 0.0;  // the master cylinder at full pressure from the start
  return d;
}

TEST(HydraulicModulator, NeverExceedsTheValveRateLimits) {
  // Random valve commands and random torque demands, with the pedal still rising: every step's
  // pressure change is within the inlet's and the outlet's rate caps (controller/README.md,
  // "Hydraulic brakes", eq. H2).
  const HydraulicDef d;
  HydraulicModulator m(d, kH);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> mode(-1, 1), hold_for(1, 80);
  std::uniform_real_distribution<double> demand(0.0, 4000.0);
  const double up = d.build_rate_pa_per_s * kH * (1.0 + 1e-12);
  const double down = d.dump_rate_pa_per_s * kH * (1.0 + 1e-12);
  double p = m.pressure_pa();
  for (int block = 0; block < 400; ++block) {
    const bool direct = block % 2 == 0;
    const auto v = static_cast<ValveMode>(mode(rng));
    const double t = demand(rng);
    for (int i = hold_for(rng); i > 0; --i) {
      if (direct) {
        m.AdvanceValves(v);
      } else {
        m.AdvanceTorque(t);
      }
      const double dp = m.pressure_pa() - p;
      ASSERT_LE(dp, up) << "block " << block;
      ASSERT_GE(dp, -down) << "block " << block;
      ASSERT_GE(m.pressure_pa(), 0.0);
      ASSERT_LE(m.pressure_pa(), m.master_pressure_pa() * (1.0 + 1e-12));
      p = m.pressure_pa();
    }
  }
}

TEST(HydraulicModulator, BuildFollowsTheRateCapThenTheOrificeClosedForm) {
  // From 0 with the master cylinder at p_mc: p = r t until p_mc − p = r τ, then
  // p = p_mc − r τ e^(−(t − t1)/τ), t1 = (p_mc − r τ)/r.
  const HydraulicDef d = StepPedal();
  HydraulicModulator m(d, kH);
  const double r = d.build_rate_pa_per_s, tau = d.build_time_constant_s;
  const double p_mc = d.master_pressure_pa, t1 = (p_mc - r * tau) / r;
  for (int i = 1; i <= 2000; ++i) {
    m.AdvanceValves(ValveMode::kBuild);
    const double t = i * kH;
    const double expected = t <= t1 ? r * t : p_mc - r * tau * std::exp(-(t - t1) / tau);
    ASSERT_NEAR(m.pressure_pa(), expected, 1e-6 * p_mc) << "t = " << t;
  }
}

TEST(HydraulicModulator, HoldHoldsThePressureExactly) {
  HydraulicDef d = StepPedal();
  d.inlet_dead_time_s = d.outlet_dead_time_s = 0.0;
  HydraulicModulator m(d, kH);
  for (int i = 0; i < 300; ++i) m.AdvanceValves(ValveMode::kBuild);
  const double held = m.pressure_pa();
  ASSERT_GT(held, 1e6);
  for (int i = 0; i < 5000; ++i) {
    m.AdvanceValves(ValveMode::kHold);
    ASSERT_EQ(m.pressure_pa(), held);
    ASSERT_EQ(m.valve(), ValveMode::kHold);
  }
}

TEST(HydraulicModulator, DeadTimeDelaysEachValveByWholeSteps) {
  // 3 ms at 0.1 ms: the pressure keeps rising for exactly 30 steps after the hold command, then
  // stays; a dump command starts lowering it exactly 30 steps later.
  const HydraulicDef d = StepPedal();
  HydraulicModulator m(d, kH);
  ASSERT_EQ(m.inlet_delay_steps(), 30);
  ASSERT_EQ(m.outlet_delay_steps(), 30);
  for (int i = 0; i < 200; ++i) m.AdvanceValves(ValveMode::kBuild);
  double p = m.pressure_pa();
  for (int i = 1; i <= 60; ++i) {
    m.AdvanceValves(ValveMode::kHold);
    if (i <= 30) {
      ASSERT_GT(m.pressure_pa(), p) << "step " << i;
    } else {
      ASSERT_EQ(m.pressure_pa(), p) << "step " << i;
    }
    p = m.pressure_pa();
  }
  for (int i = 1; i <= 60; ++i) {
    m.AdvanceValves(ValveMode::kDump);
    if (i <= 30) {
      ASSERT_EQ(m.pressure_pa(), p) << "step " << i;
    } else {
      ASSERT_LT(m.pressure_pa(), p) << "step " << i;
    }
    p = m.pressure_pa();
  }
}

TEST(HydraulicModulator, DumpEmptiesTheCaliperToZero) {
  HydraulicDef d = StepPedal();
  d.accumulator_volume_m3 = 1.0;  // room for everything
  HydraulicModulator m(d, kH);
  for (int i = 0; i < 1000; ++i) m.AdvanceValves(ValveMode::kBuild);
  const double p0 = m.pressure_pa();
  for (int i = 0; i < 10000; ++i) m.AdvanceValves(ValveMode::kDump);  // 1 s: ~33 τ
  EXPECT_LT(m.pressure_pa(), 1e-6 * p0);
  EXPECT_GE(m.pressure_pa(), 0.0);
}

TEST(HydraulicModulator, AFullAccumulatorStopsTheDumpUntilThePumpEmptiesIt) {
  // Volume is conserved: what leaves the caliper, c Δp, is in the accumulator, less what the pump
  // returned (q t).
  HydraulicDef d = StepPedal();
  d.inlet_dead_time_s = d.outlet_dead_time_s = 0.0;
  d.accumulator_volume_m3 = 0.3e-6;  // 20 bar of the default caliper's compliance
  d.pump_rate_m3_per_s = 1e-6;
  HydraulicModulator m(d, kH);
  for (int i = 0; i < 1000; ++i) m.AdvanceValves(ValveMode::kBuild);
  const double p0 = m.pressure_pa();
  int steps = 0;
  for (; steps < 200; ++steps) m.AdvanceValves(ValveMode::kDump);
  const double c = d.caliper_compliance_m3_per_pa;
  const double pumped = d.pump_rate_m3_per_s * steps * kH;
  // Full: the accumulator holds its volume and the caliper lost exactly that plus the pump's.
  EXPECT_NEAR(m.accumulator_m3(), d.accumulator_volume_m3, 1e-15);
  // (The pump idles on the first step, the accumulator still empty.)
  EXPECT_NEAR(c * (p0 - m.pressure_pa()), d.accumulator_volume_m3 + pumped,
              1.01 * d.pump_rate_m3_per_s * kH);
  // From here the dump goes exactly as fast as the pump makes room: c p' = −q.
  const double p1 = m.pressure_pa();
  for (int i = 0; i < 100; ++i) m.AdvanceValves(ValveMode::kDump);
  EXPECT_NEAR(p1 - m.pressure_pa(), d.pump_rate_m3_per_s * 100 * kH / c, 1e-6 * p1);
}

TEST(HydraulicModulator, EachCaliperSpillsItsOwnComplianceOfFluidPerBarIntoTheAccumulator) {
  // The same dump from the same pressure: the rear caliper's smaller piston takes, and gives
  // back, its own compliance's worth of fluid, not the front's.
  HydraulicDef d = StepPedal();
  d.inlet_dead_time_s = d.outlet_dead_time_s = 0.0;  // no overlap: all that leaves is spilled
  d.accumulator_volume_m3 = 1.0;                     // room for everything
  d.pump_rate_m3_per_s = 0.0;
  HydraulicModulator front(d, kH), rear(d, kH, /*rear_axle=*/true);
  for (int i = 0; i < 1000; ++i) {
    front.AdvanceValves(ValveMode::kBuild);
    rear.AdvanceValves(ValveMode::kBuild);
  }
  const double p0 = front.pressure_pa();
  for (int i = 0; i < 300; ++i) {
    front.AdvanceValves(ValveMode::kDump);
    rear.AdvanceValves(ValveMode::kDump);
  }
  EXPECT_NEAR(front.accumulator_m3(), d.caliper_compliance_m3_per_pa * (p0 - front.pressure_pa()),
              1e-15);
  EXPECT_NEAR(rear.accumulator_m3(),
              d.rear_caliper_compliance_m3_per_pa * (p0 - rear.pressure_pa()), 1e-15);
  EXPECT_LT(rear.accumulator_m3(), 0.5 * front.accumulator_m3());
}

TEST(HydraulicModulator, TorqueIsPadFrictionTimesCaliperFactorTimesPressure) {
  const HydraulicDef d = StepPedal();
  HydraulicModulator front(d, kH), rear(d, kH, /*rear_axle=*/true);
  for (int i = 0; i < 400; ++i) {
    front.AdvanceValves(ValveMode::kBuild);
    rear.AdvanceValves(ValveMode::kBuild);
  }
  EXPECT_DOUBLE_EQ(front.torque_nm(), d.pad_mu * d.front_caliper_factor_m3 * front.pressure_pa());
  EXPECT_DOUBLE_EQ(rear.torque_nm(), d.pad_mu * d.rear_caliper_factor_m3 * rear.pressure_pa());
  EXPECT_EQ(front.pressure_pa(), rear.pressure_pa());
}

TEST(HydraulicModulator, PressureControllerTracksATorqueDemandWithinItsBand) {
  // After the build-up, the delivered torque stays within the band (plus one step's rate) of
  // the demand, through both valves' dead times, up and down.
  const HydraulicDef d;
  HydraulicModulator m(d, kH);
  const double g = m.gain_nm_per_pa();
  const double tol = g * (d.pressure_band_pa + d.dump_rate_pa_per_s * kH);
  for (double demand : {1200.0, 500.0, 1500.0, 0.0}) {
    for (int i = 0; i < 3000; ++i) {
      m.AdvanceTorque(demand);
      if (i >= 1500) {
        ASSERT_NEAR(m.torque_nm(), demand, tol) << "demand " << demand;
      }
    }
  }
}

TEST(HydraulicModulator, PressureControllerCannotExceedTheMasterCylinder) {
  const HydraulicDef d;
  HydraulicModulator m(d, kH);
  for (int i = 0; i < 10000; ++i) {
    m.AdvanceTorque(1e6);
    ASSERT_LE(m.pressure_pa(), m.master_pressure_pa());
  }
  EXPECT_NEAR(m.pressure_pa(), d.master_pressure_pa, 1e-6 * d.master_pressure_pa);
}

TEST(HydraulicModulator, TreatsNonFiniteDemandAsNoBraking) {
  // The inlet valve is open at rest, so the pedal's first dead time reaches the caliper before
  // the controller's first command does; after that the pressure stays within the band of 0.
  const HydraulicDef d;
  HydraulicModulator m(d, kH);
  for (int i = 0; i < 2000; ++i) m.AdvanceTorque(std::nan(""));
  EXPECT_LE(m.pressure_pa(), d.pressure_band_pa);
}

TEST(HydraulicModulator, RefusesDefinitionsOutsideTheirRulesNamingTheKey) {
  auto refused = [](auto edit) {
    HydraulicDef d;
    edit(d);
    try {
      ValidateHydraulicDef(d);
    } catch (const ConfigError& e) {
      return e.key();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refused([](HydraulicDef& d) { d.pad_mu = 0.0; }), "brake.hydraulic.pad_mu");
  EXPECT_EQ(refused([](HydraulicDef& d) { d.build_rate_pa_per_s = -1.0; }),
            "brake.hydraulic.build_rate_pa_per_s");
  EXPECT_EQ(refused([](HydraulicDef& d) { d.inlet_dead_time_s = 0.5; }),
            "brake.hydraulic.inlet_dead_time_s");
  EXPECT_EQ(refused([](HydraulicDef& d) { d.accumulator_volume_m3 = 0.0; }),
            "brake.hydraulic.accumulator_volume_m3");
  EXPECT_EQ(refused([](HydraulicDef& d) { d.rear_caliper_compliance_m3_per_pa = 0.0; }),
            "brake.hydraulic.rear_caliper_compliance_m3_per_pa");
  EXPECT_EQ(refused([](HydraulicDef& d) { d.pedal_rate_pa_per_s = std::nan(""); }),
            "brake.hydraulic.pedal_rate_pa_per_s");
  EXPECT_EQ(refused([](HydraulicDef&) {}), "accepted");
}

TEST(HydraulicModulator, RefusesABandWhoseTorqueReachesTheLeadATorqueCommandMayKeep) {
  // A band 5 % wider than kMaxCommandLeadNm at the front caliper is refused, 5 % narrower taken.
  HydraulicDef d;
  const double limit_pa = kMaxCommandLeadNm / (d.pad_mu * d.front_caliper_factor_m3);
  d.pressure_band_pa = 1.05 * limit_pa;
  try {
    ValidateHydraulicDef(d);
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "brake.hydraulic.pressure_band_pa");
  }
  d.pressure_band_pa = 0.95 * limit_pa;
  EXPECT_NO_THROW(ValidateHydraulicDef(d));
}

}  // namespace
}  // namespace brakelab
