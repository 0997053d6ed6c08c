#include "brakelab/tire/burckhardt_tire.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

BurckhardtTire Preset(const std::string& name, double theta = 1.0) {
  BurckhardtDef d;
  d.c = *BurckhardtPreset(name);
  d.theta = theta;
  return BurckhardtTire(d);
}

TEST(BurckhardtTire, GivesZeroFrictionAtZeroSlip) {
  for (const auto& name : BurckhardtPresetNames()) EXPECT_EQ(Preset(name).Mu(0.0), 0.0) << name;
}

// docs/design.md §2 table, with the precision it is printed to: each value must round to the table.
struct TableRow {
  const char* name;
  double slip_opt, slip_tol, mu_max, mu_tol;
};
constexpr TableRow kTable[] = {
    {"dry_asphalt", 0.170, 0.0005, 1.17, 0.005},
    {"wet_asphalt", 0.131, 0.0005, 0.80, 0.005},
    {"dry_concrete", 0.16, 0.005, 1.09, 0.005},
    {"cobblestone_dry", 0.40, 0.005, 1.00, 0.005},
    {"cobblestone_wet", 0.14, 0.005, 0.38, 0.005},
    {"snow", 0.06, 0.005, 0.19, 0.005},
    {"ice", 0.03, 0.005, 0.05, 0.005},
};

TEST(BurckhardtTire, MatchesTheOptimalSlipAndPeakFrictionOfEveryPresetInTheDesignTable) {
  ASSERT_EQ(BurckhardtPresetNames().size(), std::size(kTable));
  for (const TableRow& row : kTable) {
    const BurckhardtTire t = Preset(row.name);
    EXPECT_NEAR(t.OptimalSlip(), row.slip_opt, row.slip_tol) << row.name;
    EXPECT_NEAR(t.MuMax(), row.mu_max, row.mu_tol) << row.name;
  }
}

TEST(BurckhardtTire, PeaksAtTheClosedFormOptimalSlip) {
  for (const auto& name : BurckhardtPresetNames()) {
    const BurckhardtTire t = Preset(name);
    const double s = t.OptimalSlip();
    EXPECT_NEAR(t.MuSlope(s), 0.0, 1e-12) << name;
    EXPECT_GT(t.MuMax(), t.Mu(s - 1e-3)) << name;
    EXPECT_GT(t.MuMax(), t.Mu(s + 1e-3)) << name;
  }
}

TEST(BurckhardtTire, IsOddInSlip) {
  const BurckhardtTire t = Preset("wet_asphalt");
  for (double s : {0.01, 0.1, 0.3, 0.9, 1.0}) {
    EXPECT_EQ(t.Mu(-s), -t.Mu(s));
    EXPECT_EQ(t.MuSlope(-s), t.MuSlope(s));
  }
}

TEST(BurckhardtTire, ScalesFrictionLinearlyWithTheta) {
  EXPECT_DOUBLE_EQ(Preset("snow", 0.5).Mu(0.2), 0.5 * Preset("snow").Mu(0.2));
  EXPECT_DOUBLE_EQ(Preset("snow", 0.5).MuMax(), 0.5 * Preset("snow").MuMax());
}

TEST(BurckhardtTire, SlopeMatchesAFiniteDifferenceOfMu) {
  const BurckhardtTire t = Preset("dry_asphalt");
  for (double s : {0.02, 0.1, 0.17, 0.5}) {
    const double fd = (t.Mu(s + 1e-6) - t.Mu(s - 1e-6)) / 2e-6;
    EXPECT_NEAR(t.MuSlope(s), fd, 1e-6);
  }
}

std::string RefusedKey(BurckhardtCoefficients c, double theta = 1.0) {
  try {
    BurckhardtTire t({c, theta, "custom"});
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "";
}

TEST(BurckhardtTire, RefusesCoefficientsWhoseFrictionTurnsNegativeOnTheSlipRange) {
  // μ(1) = 1.2 (1 − e^−23) − 1.3 < 0: the tire would push the wheel along its slide.
  EXPECT_EQ(RefusedKey({1.2, 23.0, 1.3}), "c3");
  EXPECT_EQ(RefusedKey({1.2801, 23.99, 50.0}), "c3");
  // The boundary μ(1) = 0 is a physical (if extreme) curve and is accepted.
  EXPECT_EQ(RefusedKey({1.2, 23.0, 1.2 * -std::expm1(-23.0)}), "");
}

TEST(BurckhardtTire, RefusesAPeakFrictionAboveTheBound) {
  const BurckhardtCoefficients slick_typo{2.5, 20.0, 0.1};  // peaks near 2.4
  EXPECT_EQ(RefusedKey(slick_typo), "c1");
  // Dry asphalt peaks at 1.17: θ = 1.7 gives 1.99 (accepted), θ = 1.8 gives 2.10 (refused).
  EXPECT_EQ(RefusedKey(*BurckhardtPreset("dry_asphalt"), 1.7), "");
  EXPECT_EQ(RefusedKey(*BurckhardtPreset("dry_asphalt"), 1.8), "tire.theta");
  for (const auto& name : BurckhardtPresetNames())
    EXPECT_EQ(RefusedKey(*BurckhardtPreset(name)), "");
}

}  // namespace
}  // namespace brakelab
