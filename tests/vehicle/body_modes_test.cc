// The closed forms of vehicle/body_modes.h on their own: they reduce to the textbook forms in
// the limits where those hold (docs/design.md §9, "Body pitch and roll: closed forms and the
// Bullet car"). tests/plugin/bullet_car_body_test.cc holds the Bullet car to them.
#include "brakelab/vehicle/body_modes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace brakelab {
namespace {

// A car whose corners are nearly rigid and whose wheels are nearly massless and spinless: the
// rigid-car forms must come out.
CarDef StiffLightCar() {
  CarDef d;
  d.suspension_stiffness_npm = 1e10;
  d.tire_vertical_stiffness_npm = 1e10;
  d.wheel_mass_kg = 1e-6;
  d.wheel_inertia_kgm2 = 1e-9;
  return d;
}

TEST(BodyModes, ReducesToTheRigidCarsLiftOffThresholdsWhenTheCornersAreStiff) {
  const CarDef d = StiffLightCar();
  const LiftOffThresholds t = ComputeLiftOffThresholds(d, ComputeBodyModes(d));
  const double g = d.gravity_mps2, h = d.cg_height_m;
  EXPECT_NEAR(t.rear_decel_mps2, g * d.cg_to_front_axle_m / h, 1e-6 * g);        // μ h > a
  EXPECT_NEAR(t.inner_lateral_mps2, g * d.track_width_m / (2.0 * h), 1e-6 * g);  // t/(2h)
}

TEST(BodyModes, LowersTheLiftOffThresholdsByTheBodysCompliance) {
  const CarDef d;  // 13.5 cm of static sag: the settled pitch and roll move the CG
  const LiftOffThresholds t = ComputeLiftOffThresholds(d, ComputeBodyModes(d));
  EXPECT_LT(t.rear_decel_mps2, t.rear_decel_rigid_mps2);
  EXPECT_LT(t.inner_lateral_mps2, t.inner_lateral_rigid_mps2);
  EXPECT_LT(t.rear_decel_dynamic_mps2, t.rear_decel_mps2);
  EXPECT_LT(t.inner_lateral_dynamic_mps2, t.inner_lateral_mps2);
}

TEST(BodyModes, LiftsTheLighterAxlesInnerWheelFirst) {
  // The same corners front and rear split the transfer evenly, so the inner wheel of the axle
  // with the smaller static load goes first, at 2 min(a, b)/L of the whole car's threshold.
  CarDef d;  // a < b: the rear is the lighter axle
  LiftOffThresholds t = ComputeLiftOffThresholds(d, ComputeBodyModes(d));
  EXPECT_NEAR(t.inner_first_lateral_mps2,
              t.inner_lateral_mps2 * 2.0 * d.cg_to_front_axle_m / d.wheelbase_m, 1e-9);
  d.cg_to_front_axle_m = d.wheelbase_m - d.cg_to_front_axle_m;  // mirrored: the front is lighter
  t = ComputeLiftOffThresholds(d, ComputeBodyModes(d));
  EXPECT_NEAR(t.inner_first_lateral_mps2,
              t.inner_lateral_mps2 * 2.0 * (d.wheelbase_m - d.cg_to_front_axle_m) / d.wheelbase_m,
              1e-9);
}

TEST(BodyModes, SettlesThePitchStepAtTheSteadyPitch) {
  const BodyModes m = ComputeBodyModes(CarDef{});
  EXPECT_NEAR(m.pitch_share[0] + m.pitch_share[1], 1.0, 1e-12);
  EXPECT_NEAR(PitchStepResponseRad(m, 5.0, 30.0), 5.0 * m.pitch_per_decel_radpmps2, 1e-12);
  EXPECT_DOUBLE_EQ(PitchStepResponseRad(m, 5.0, 0.0), 0.0);
}

// The peak of the pitch step against a brute-force scan of 300 000 points over the same three
// periods: the refined peak is at least as high and its time within the scan's spacing, for the
// default car and a softer, less damped one.
TEST(BodyModes, FindsThePitchStepsPeakAsABruteForceScanDoes) {
  CarDef soft;
  soft.suspension_stiffness_npm *= 0.6;
  soft.suspension_damping_nspm *= 0.5;
  for (const CarDef& d : {CarDef{}, soft}) {
    const BodyModes m = ComputeBodyModes(d);
    const double period = 1.0 / m.heave_pitch[0].natural_frequency_hz;
    constexpr int kScan = 300000;
    double peak = 0.0, peak_t = 0.0;
    for (int i = 1; i <= kScan; ++i) {
      const double t = 3.0 * period * i / kScan;
      const double v = PitchStepResponseRad(m, 1.0, t);
      if (v > peak) {
        peak = v;
        peak_t = t;
      }
    }
    const double found = (1.0 + m.pitch_step_overshoot) * m.pitch_per_decel_radpmps2;
    EXPECT_GE(found, peak * (1.0 - 1e-15));
    EXPECT_LE(found, peak * (1.0 + 1e-9));
    EXPECT_NEAR(m.pitch_step_peak_time_s, peak_t, 3.0 * period / kScan);
    EXPECT_GT(m.pitch_step_overshoot, 0.0);
  }
}

TEST(BodyModes, SplitsTheCoupledHeaveAndPitchModesApartFromTheUncoupledOnes) {
  // Coupling pushes two eigenvalues apart: the lower mode lies below both the heave (√(4k/m_s))
  // and the pitch frequency, the upper above both.
  const CarDef d;
  const BodyModes m = ComputeBodyModes(d);
  const double heave_hz =
      std::sqrt(4.0 * m.corner_static_stiffness_npm / m.sprung_mass_kg) / (2.0 * std::numbers::pi);
  EXPECT_LT(m.heave_pitch[0].natural_frequency_hz,
            std::min(heave_hz, m.pitch.natural_frequency_hz));
  EXPECT_GT(m.heave_pitch[1].natural_frequency_hz,
            std::max(heave_hz, m.pitch.natural_frequency_hz));
}

TEST(BodyModes, TakesTheTireSpringInSeriesWithTheSuspension) {
  const CarDef d;
  const BodyModes with_tire = ComputeBodyModes(d);
  CarDef rigid = d;
  rigid.tire_vertical_stiffness_npm = 1e12;
  const BodyModes rigid_tire = ComputeBodyModes(rigid);
  const double k = d.suspension_stiffness_npm, kt = d.tire_vertical_stiffness_npm;
  EXPECT_NEAR(with_tire.corner_static_stiffness_npm, k * kt / (k + kt), 1e-9 * k);
  // Softer corner: more pitch per g; the damper sees less of the motion: less damping.
  EXPECT_GT(with_tire.pitch_per_decel_radpmps2, 1.1 * rigid_tire.pitch_per_decel_radpmps2);
  EXPECT_LT(with_tire.pitch.damping_ratio, rigid_tire.pitch.damping_ratio);
}

TEST(BodyModes, TipsOverFromLevelExactlyWhenMuTimesHReachesA) {
  const CarDef d;
  const double mu_edge = d.cg_to_front_axle_m / d.cg_height_m;
  EXPECT_NEAR(PitchOverAngleRad(d, mu_edge), 0.0, 1e-12);
  EXPECT_GT(PitchOverAngleRad(d, 0.9 * mu_edge), 0.0);
  EXPECT_LT(PitchOverAngleRad(d, 1.1 * mu_edge), 0.0);
}

TEST(BodyModes, PitchesTheSprungCarOverAtTheRigidCarsAngleWhenTheCornersAreStiff) {
  const CarDef d = StiffLightCar();
  EXPECT_NEAR(PitchOverBodyPitchRad(d, 1.1), PitchOverAngleRad(d, 1.1), 1e-6);
}

TEST(BodyModes, NeedsMoreBodyPitchToTipTheSprungCarThanTheRigidRotation) {
  // The front springs, compressed under the whole car, lower the CG: at h = 0.85 m and μ = 1.11
  // the body must pitch 11.6° against the rigid car's 6.6°.
  CarDef d;
  d.cg_height_m = 0.85;
  EXPECT_GT(PitchOverBodyPitchRad(d, 1.11), 1.5 * PitchOverAngleRad(d, 1.11));
}

}  // namespace
}  // namespace brakelab
