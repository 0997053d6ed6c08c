#include "brakelab/regulation/step_steer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace brakelab {
namespace {

// A car trace at 1 ms: the steer ramps from t0 over 0.1 s, and the yaw rate answers as
// r(t) = r_ss (1 − e^{−(t − t50)/τ}) from 50 % of the steer (t50), at constant v_x and v_y = 0,
// so a_y = r v_x.
TraceTable FirstOrderResponse(double r_ss_degps, double tau_s, double overshoot = 0.0) {
  const double t0 = 1.0, t50 = t0 + 0.05, v = 20.0;
  TraceTable t;
  t.columns = {"t_s", "vx_mps", "vy_mps", "yaw_rate_degps", "steer_deg"};
  for (int i = 0; i <= 5100; ++i) {
    const double ti = i * 1e-3;
    const double x = ti < t50 ? 0.0 : (ti - t50) / tau_s;
    // A damped bump of `overshoot` · r_ss at x = 1 on top of the first-order rise.
    const double r = r_ss_degps * (1.0 - std::exp(-x) + overshoot * x * std::exp(1.0 - x));
    t.AddRow(std::vector<double>{ti, v, 0.0, r, 0.0});
  }
  return t;
}

TEST(EvaluateStepSteer, ReadsTheResponseTimeOfAFirstOrderYawAtNinetyPercent) {
  const StepSteerProcedure p;
  const StepSteerResponse r = EvaluateStepSteer(FirstOrderResponse(10.0, 0.1), 1.0, p);
  EXPECT_NEAR(r.steady_yaw_rate_degps, 10.0, 1e-6);
  EXPECT_NEAR(r.yaw_rate_response_time_s, 0.1 * std::log(10.0), 1.5e-3);  // τ ln 10
  EXPECT_NEAR(r.yaw_rate_overshoot_pct, 0.0, 1e-6);
  // a_y = r v_x: the same shape, the same time.
  EXPECT_NEAR(r.lateral_accel_response_time_s, 0.1 * std::log(10.0), 2.5e-3);
}

TEST(EvaluateStepSteer, ReadsTheOvershootOfAResponseThatPassesItsSteadyState) {
  const StepSteerProcedure p;
  // Steps to the right read as steps to the left: the signs follow the response.
  const StepSteerResponse r = EvaluateStepSteer(FirstOrderResponse(-8.0, 0.2, 0.5), 1.0, p);
  EXPECT_LT(r.steady_yaw_rate_degps, 0.0);
  EXPECT_GT(r.yaw_rate_overshoot_pct, 20.0);
  EXPECT_GT(r.yaw_rate_peak_time_s, 0.0);
}

TEST(StepSteerChecks, JudgeTheWorstRunAndFailAResponseThatNeverArrives) {
  StepSteerCriteria c;
  c.max_yaw_rate_response_time_s = 0.3;
  StepSteerResponse a, b;
  a.yaw_rate_response_time_s = 0.2;
  b.yaw_rate_response_time_s = 0.25;
  std::vector<RegtestCheck> k = StepSteerChecks({a, b}, c);
  ASSERT_EQ(k.size(), 1u);  // only the limits a test sets
  EXPECT_DOUBLE_EQ(k[0].measured_value, 0.25);
  EXPECT_TRUE(k[0].pass);
  b.yaw_rate_response_time_s = std::nan("");
  k = StepSteerChecks({a, b}, c);
  EXPECT_FALSE(k[0].pass);
  EXPECT_EQ(k[0].measured, "not reached");
}

}  // namespace
}  // namespace brakelab
