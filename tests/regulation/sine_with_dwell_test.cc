#include "brakelab/regulation/sine_with_dwell.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

TEST(SineWithDwellAmplitudes, StepByHalfAToTheGreaterOfSixAndAHalfAAnd270Degrees) {
  const SineWithDwellProcedure p;
  // A = 20°: 1.5A = 30° in steps of 10° while below 270°, then 270° (6.5A = 130° is less).
  const std::vector<double> a20 = SineWithDwellAmplitudes(20.0, p);
  ASSERT_EQ(a20.size(), 25u);
  EXPECT_DOUBLE_EQ(a20.front(), 30.0);
  EXPECT_DOUBLE_EQ(a20[1], 40.0);
  EXPECT_DOUBLE_EQ(a20[a20.size() - 2], 260.0);
  EXPECT_DOUBLE_EQ(a20.back(), 270.0);
  // A = 45°: 6.5A = 292.5° ≤ 300° and above 270°: the last run is 6.5A.
  const std::vector<double> a45 = SineWithDwellAmplitudes(45.0, p);
  EXPECT_DOUBLE_EQ(a45.front(), 67.5);
  EXPECT_DOUBLE_EQ(a45.back(), 292.5);
  EXPECT_EQ(a45.size(), 11u);  // 1.5A, 2A, ..., 6.5A
  // A = 50°: 6.5A = 325° > 300°: the last run is 300°.
  const std::vector<double> a50 = SineWithDwellAmplitudes(50.0, p);
  EXPECT_DOUBLE_EQ(a50.back(), 300.0);
  EXPECT_DOUBLE_EQ(a50[a50.size() - 2], 275.0);
  EXPECT_TRUE(SineWithDwellAmplitudes(std::nan(""), p).empty());
}

// A car trace of `n` rows at 1 ms whose columns the procedure reads, filled by `fill`.
template <typename Fill>
TraceTable SyntheticTrace(int n, Fill fill) {
  TraceTable t;
  t.columns = {"t_s", "y_m", "vx_mps", "vy_mps", "yaw_rate_degps", "steer_deg"};
  for (int i = 0; i < n; ++i) {
    std::vector<double> row(6, 0.0);
    row[0] = i * 1e-3;
    fill(row);
    t.AddRow(row);
  }
  return t;
}

TEST(SteeringAmplitudeAtTarget, ReadsTheFittedLineAtThreeTenthsOfG) {
  const SineWithDwellProcedure p;
  // Steady cornering, a_y = r v_x exactly: the yaw rate rises at 0.2 g/s, the steering-wheel
  // angle is 50° per g of it plus 3°; A is 3 + 50 · 0.3 = 18°.
  const double g = 9.81, v = 22.0, ratio = 16.0;
  const TraceTable t = SyntheticTrace(5000, [&](std::vector<double>& row) {
    const double ay = 0.2 * g * row[0];
    row[2] = v;
    row[4] = ay / v * 180.0 / M_PI;
    row[5] = (3.0 + 50.0 * ay / g) / ratio;
  });
  EXPECT_NEAR(SteeringAmplitudeAtTarget(t, ratio, g, p), 18.0, 1e-6);
}

TEST(EvaluateSineWithDwellRun, ReadsTheYawRateRatiosAndTheDisplacementAtTheirTimes) {
  SineWithDwellProcedure p;
  const double bos = 1.0, cos = bos + 1.0 / p.frequency_hz + p.dwell_s;
  // First steer to the left (+1): the second lobe's yaw rate is negative, peaks at −40°/s at COS
  // and decays after it as e^{−(t − COS)/0.5}; y grows at 2 m/s from BOS.
  const TraceTable t = SyntheticTrace(7000, [&](std::vector<double>& row) {
    const double tt = row[0];
    row[1] = tt > bos ? 2.0 * (tt - bos) : 0.0;
    row[4] = tt < bos + 0.5 / p.frequency_hz ? 10.0
             : tt <= cos                     ? -40.0 * (tt - bos) / (cos - bos)
                                             : -40.0 * std::exp(-(tt - cos) / 0.5);
  });
  const SineWithDwellRun r = EvaluateSineWithDwellRun(t, bos, cos, 150.0, 1, 20.0, p);
  EXPECT_NEAR(r.peak_yaw_rate_degps, 40.0, 0.02);  // the largest 1 ms sample before COS
  EXPECT_NEAR(r.ratio_1s, std::exp(-2.0), 1e-3);
  EXPECT_NEAR(r.ratio_1_75s, std::exp(-3.5), 1e-3);
  EXPECT_NEAR(r.displacement_m, 2.0 * 1.07, 1e-9);
  EXPECT_TRUE(r.displacement_judged);  // 150° ≥ 5 · 20°
  EXPECT_TRUE(r.pass);
  // The same yaw decaying slower fails the 1.0 s ratio: e^{−1} > 0.35.
  const TraceTable slow = SyntheticTrace(7000, [&](std::vector<double>& row) {
    const double tt = row[0];
    row[4] = tt <= cos ? -40.0 : -40.0 * std::exp(-(tt - cos) / 1.0);
  });
  const SineWithDwellRun s = EvaluateSineWithDwellRun(slow, bos, cos, 50.0, 1, 20.0, p);
  EXPECT_NEAR(s.ratio_1s, std::exp(-1.0), 1e-3);
  EXPECT_FALSE(s.displacement_judged);  // 50° < 5 · 20°
  EXPECT_FALSE(s.pass);
}

TEST(SineWithDwellChecks, JudgeTheWorstRunAndFailASeriesWithoutAOrPeak) {
  const SineWithDwellProcedure p;
  SineWithDwellRun a, b;
  a.ratio_1s = 0.1, a.ratio_1_75s = 0.05, a.displacement_m = 2.5, a.displacement_judged = true;
  b.ratio_1s = 0.3, b.ratio_1_75s = 0.01, b.displacement_m = 1.0, b.displacement_judged = false;
  std::vector<RegtestCheck> k = SineWithDwellChecks({a, b}, 20.0, p);
  ASSERT_EQ(k.size(), 3u);
  EXPECT_DOUBLE_EQ(k[0].measured_value, 0.3);
  EXPECT_DOUBLE_EQ(k[1].measured_value, 0.05);
  EXPECT_DOUBLE_EQ(k[2].measured_value, 2.5);  // b's 1.0 m is below 5 A: not judged
  EXPECT_TRUE(k[0].pass && k[1].pass && k[2].pass);
  b.ratio_1s = std::nan("");  // b never yawed into the second lobe
  k = SineWithDwellChecks({a, b}, 20.0, p);
  EXPECT_FALSE(k[0].pass);
  EXPECT_EQ(k[0].measured, "no yaw-rate peak in 1 of 2 runs");
  for (const RegtestCheck& c : SineWithDwellChecks({a}, std::nan(""), p)) {
    EXPECT_FALSE(c.pass) << c.criterion;
    EXPECT_EQ(c.measured, "no A");
  }
}

TEST(SineWithDwellProcedure, RefusesAFitWindowThatMissesItsTarget) {
  SineWithDwellProcedure p;
  p.sis_fit_max_g = 0.2;  // below 0.3 g
  try {
    ValidateSineWithDwellProcedure(p);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sine_with_dwell.sis_fit_max_g");
  }
}

}  // namespace
}  // namespace brakelab
