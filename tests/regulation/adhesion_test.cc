// ECE R13-H Annex 6's arithmetic (regulation/adhesion.h) against closed forms: the crossing
// times, the braking rate and the axle and weighted adhesion coefficients.
#include "brakelab/regulation/adhesion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace brakelab {
namespace {

// v = v0 − a t: the crossing of any speed is at (v0 − v)/a, interpolated between samples.
TEST(RegtestArithmetic, CrossingTimeInterpolatesBetweenSamples) {
  EXPECT_DOUBLE_EQ(CrossingTime({0.0, 1.0, 2.0}, {10.0, 8.0, 6.0}, 7.0), 1.5);
  EXPECT_DOUBLE_EQ(CrossingTime({0.0, 1.0, 2.0}, {10.0, 8.0, 6.0}, 8.0), 1.0);
}

TEST(RegtestArithmetic, CrossingTimeIsNanForASpeedNeverReached) {
  EXPECT_TRUE(std::isnan(CrossingTime({0.0, 1.0}, {10.0, 8.0}, 5.0)));
}

// A constant deceleration a: t(45 → 15 km/h) = (30/3.6)/a, so z_AL = 0.849 a / (30/3.6).
TEST(RegtestArithmetic, BrakingRateOfAConstantDecelerationIsTheAnnexConstantOverTheTime) {
  const double a = 6.0;
  std::vector<double> t, v;
  for (int i = 0; i <= 300; ++i) {
    t.push_back(0.01 * i);
    v.push_back(55.0 / 3.6 - a * t.back());
  }
  EXPECT_NEAR(BrakingRate(t, v, 45.0, 15.0, 0.849), 0.849 * a / (30.0 / 3.6), 1e-12);
}

AxleLoads Loads() {
  AxleLoads l;
  l.mass_kg = 1000.0;
  l.gravity_mps2 = 9.81;
  l.front_n = 5500.0;
  l.rear_n = 1000.0 * 9.81 - 5500.0;
  l.cg_height_m = 0.55;
  l.wheelbase_m = 2.6;
  return l;
}

// Front axle alone at adhesion k, load transfer h/E z P g onto it, no rolling resistance:
// z P g = k (F_f + (h/E) z P g), so z = k F_f / (P g (1 − k h/E)); k_f gives k back.
TEST(RegtestArithmetic, FrontAxleAdhesionInvertsTheLoadTransferOntoTheFrontAxle) {
  const AxleLoads l = Loads();
  const double k = 0.8, pg = l.mass_kg * l.gravity_mps2;
  const double z = k * l.front_n / (pg * (1.0 - k * l.cg_height_m / l.wheelbase_m));
  EXPECT_NEAR(FrontAxleAdhesion(z, l, 0.0), k, 1e-12);
}

// Rear axle alone: z P g = k (F_r − (h/E) z P g), z = k F_r / (P g (1 + k h/E)).
TEST(RegtestArithmetic, RearAxleAdhesionInvertsTheLoadTransferOffTheRearAxle) {
  const AxleLoads l = Loads();
  const double k = 0.3, pg = l.mass_kg * l.gravity_mps2;
  const double z = k * l.rear_n / (pg * (1.0 + k * l.cg_height_m / l.wheelbase_m));
  EXPECT_NEAR(RearAxleAdhesion(z, l, 0.0), k, 1e-12);
}

// The annex subtracts the unbraked axle's rolling resistance from the braking force.
TEST(RegtestArithmetic, AxleAdhesionSubtractsTheUnbrakedAxlesRollingResistance) {
  const AxleLoads l = Loads();
  const double z = 0.5, pg = l.mass_kg * l.gravity_mps2, he = l.cg_height_m / l.wheelbase_m;
  EXPECT_NEAR(FrontAxleAdhesion(z, l, 0.015),
              (z * pg - 0.015 * l.rear_n) / (l.front_n + he * z * pg), 1e-12);
  EXPECT_NEAR(RearAxleAdhesion(z, l, 0.010),
              (z * pg - 0.010 * l.front_n) / (l.rear_n - he * z * pg), 1e-12);
}

// The dynamic axle loads sum to P g, so equal axle adhesions weight to themselves.
TEST(RegtestArithmetic, WeightedAdhesionOfEqualAxlesIsThatAdhesion) {
  EXPECT_NEAR(WeightedAdhesion(0.9, 0.9, 0.7, Loads()), 0.9, 1e-12);
}

TEST(RegtestArithmetic, WeightedAdhesionWeightsByTheDynamicAxleLoads) {
  const AxleLoads l = Loads();
  const double pg = l.mass_kg * l.gravity_mps2, z = 0.7;
  const double ff = l.front_n + l.cg_height_m / l.wheelbase_m * z * pg;
  EXPECT_NEAR(WeightedAdhesion(1.0, 0.0, z, l), ff / pg, 1e-12);
}

// max |y_m| over the trace, whichever side of the centre line it is on.
}  // namespace
}  // namespace brakelab
