// TireModel::Force, the resultant-slip combined force every curve inherits (tire/README.md,
// "Combined slip"), on the seven Burckhardt presets and on a tabulated curve.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "brakelab/tire/burckhardt_tire.h"
#include "brakelab/tire/tabulated_tire.h"

namespace brakelab {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kFz = 3500.0;

BurckhardtTire Preset(const std::string& name) {
  BurckhardtDef d;
  d.c = *BurckhardtPreset(name);
  d.label = name;
  return BurckhardtTire(d);
}

TabulatedTire Table() {
  return TabulatedTire({{0.0, 0.05, 0.15, 0.4, 1.0}, {0.0, 0.7, 1.0, 0.85, 0.75}, 1.0});
}

std::vector<double> Grid(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i <= n; ++i) v.push_back(lo + (hi - lo) * i / n);
  return v;
}

TEST(CombinedSlip, ReducesBitExactlyToThePureLongitudinalForceAtZeroSlipAngle) {
  for (const auto& name : BurckhardtPresetNames()) {
    const BurckhardtTire t = Preset(name);
    for (double k : {0.0, 0.003, 0.01, 0.05, t.OptimalSlip(), 0.3, 0.77, 1.0, 1.4}) {
      for (double sign : {1.0, -1.0}) {
        for (double zero_angle : {0.0, -0.0}) {
          const TireForce f = t.Force({sign * k, zero_angle, kFz});
          EXPECT_EQ(f.fx_n, kFz * t.Mu(sign * k)) << name << " kappa " << sign * k;
          EXPECT_EQ(f.fy_n, 0.0) << name;
          EXPECT_EQ(f.mz_nm, 0.0) << name;
        }
      }
    }
  }
}

TEST(CombinedSlip, NeverLeavesTheFrictionCircle) {
  for (const auto& name : BurckhardtPresetNames()) {
    const BurckhardtTire t = Preset(name);
    double largest = 0.0;
    for (double k : Grid(-1.0, 1.0, 200)) {
      for (double a : Grid(-kPi / 2, kPi / 2, 180)) {
        const TireForce f = t.Force({k, a, kFz});
        largest = std::max(largest, std::hypot(f.fx_n, f.fy_n));
      }
    }
    EXPECT_LE(largest, kFz * t.MuMax() * (1.0 + 1e-12)) << name;
    // The grid passes within a slip step of the peak, so the circle is also reached.
    EXPECT_GT(largest, kFz * t.MuMax() * 0.99) << name;
  }
}

TEST(CombinedSlip, LockedWheelForceIsExactlyOppositeItsSlidingDirection) {
  for (const auto& name : BurckhardtPresetNames()) {
    const BurckhardtTire t = Preset(name);
    for (double a : Grid(-kPi / 2, kPi / 2, 36)) {
      const TireForce f = t.Force({1.0, a, kFz});
      // The force vector in the heading frame is (−fx_n, fy_n) (fx_n is braking-positive); a
      // locked wheel's patch slides with the hub, along (cos α, sin α).
      const double tol = 1e-12 * kFz;
      EXPECT_NEAR(-f.fx_n, -kFz * t.Mu(1.0) * std::cos(a), tol) << name << " alpha " << a;
      EXPECT_NEAR(f.fy_n, -kFz * t.Mu(1.0) * std::sin(a), tol) << name << " alpha " << a;
    }
  }
}

TEST(CombinedSlip, OpposesThePatchSlipVelocityForAnyRollingState) {
  const BurckhardtTire t = Preset("wet_asphalt");
  for (double vx : {0.5, 5.0, 30.0}) {
    for (double vy : {-3.0, -0.2, 0.1, 2.0}) {
      for (double rolling : {0.0, 0.3 * vx, 0.95 * vx, 1.2 * vx}) {
        const double kappa = (vx - rolling) / vx;
        const double alpha = std::atan2(vy, vx);
        const TireForce f = t.Force({kappa, alpha, kFz});
        const double sx = vx - rolling, sy = vy;  // slip velocity of the patch over the road
        const double fx = -f.fx_n, fy = f.fy_n;   // force in the heading frame
        const double norm = std::hypot(fx, fy) * std::hypot(sx, sy);
        EXPECT_NEAR(fx * sy - fy * sx, 0.0, 1e-12 * norm);  // parallel
        EXPECT_LT(fx * sx + fy * sy, 0.0);                  // and opposite
      }
    }
  }
}

TEST(CombinedSlip, SideForceIsOddAndBrakingForceEvenInSlipAngle) {
  for (const auto& name : BurckhardtPresetNames()) {
    const BurckhardtTire t = Preset(name);
    for (double k : {-0.5, 0.0, 0.08, 1.0}) {
      for (double a : {0.01, 0.1, 0.7, kPi / 2}) {
        EXPECT_EQ(t.Force({k, -a, kFz}).fy_n, -t.Force({k, a, kFz}).fy_n) << name;
        EXPECT_EQ(t.Force({k, -a, kFz}).fx_n, t.Force({k, a, kFz}).fx_n) << name;
      }
    }
  }
}

TEST(CombinedSlip, SideForceFallsAsBrakingSlipRises) {
  for (const auto& name : BurckhardtPresetNames()) {
    const BurckhardtTire t = Preset(name);
    for (double a : {0.02, 0.1, 0.3}) {
      double previous = std::abs(t.Force({0.0, a, kFz}).fy_n);
      for (double k : Grid(0.01, 1.0, 99)) {
        const double fy = std::abs(t.Force({k, a, kFz}).fy_n);
        EXPECT_LT(fy, previous) << name << " alpha " << a << " kappa " << k;
        previous = fy;
      }
    }
  }
}

TEST(CombinedSlip, BrakingForceFallsAsSlipAngleRises) {
  for (const auto& name : BurckhardtPresetNames()) {
    const BurckhardtTire t = Preset(name);
    for (double k : {0.05, 0.2, 0.6}) {
      double previous = t.Force({k, 0.0, kFz}).fx_n;
      for (double a : Grid(0.01, 1.5, 149)) {
        const double fx = t.Force({k, a, kFz}).fx_n;
        EXPECT_LT(fx, previous) << name << " kappa " << k << " alpha " << a;
        previous = fx;
      }
    }
  }
}

TEST(CombinedSlip, TabulatedTireInheritsTheExactReductionTheCircleAndTheLockedWheel) {
  const TabulatedTire t = Table();
  for (double k : {-1.0, -0.1, 0.0, 0.05, 0.2, 1.0}) {
    EXPECT_EQ(t.Force({k, 0.0, kFz}).fx_n, kFz * t.Mu(k));
  }
  for (double k : Grid(-1.0, 1.0, 100)) {
    for (double a : Grid(-kPi / 2, kPi / 2, 90)) {
      const TireForce f = t.Force({k, a, kFz});
      EXPECT_LE(std::hypot(f.fx_n, f.fy_n), kFz * t.MuMax() * (1.0 + 1e-12));
    }
  }
  for (double a : {-1.2, -0.3, 0.2, 0.9}) {
    const TireForce f = t.Force({1.0, a, kFz});
    EXPECT_NEAR(f.fx_n, kFz * t.Mu(1.0) * std::cos(a), 1e-12 * kFz);
    EXPECT_NEAR(f.fy_n, -kFz * t.Mu(1.0) * std::sin(a), 1e-12 * kFz);
  }
}

TEST(CombinedSlip, GivesNoForceWithoutLoad) {
  const TireForce f = Preset("dry_asphalt").Force({0.2, 0.1, 0.0});
  EXPECT_EQ(f.fx_n, 0.0);
  EXPECT_EQ(f.fy_n, 0.0);
}

}  // namespace
}  // namespace brakelab
