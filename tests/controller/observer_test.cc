#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "brakelab/controller/disturbance_observer.h"

namespace brakelab {
namespace {

// x2' = F θ + G u + D with exact measurements and an exact model (θ̂ = θ): the NDO error obeys
// D̂' = κ (D − D̂), so after a step in D it reaches (1 − e^(−κt)) D.
TEST(Ndo, ConvergesToAStepDisturbanceWithTimeConstantOneOverKappa) {
  const double kappa = 20.0, dt = 1e-5, d = 150.0;
  auto ndo = MakeNdo({kappa});
  ndo->Reset();
  double x2 = 0.0, t = 0.0;
  double at_tau = NAN;
  for (int k = 0; t < 0.5; ++k) {
    const double f = -3.0 * x2, g = 0.05, theta = 0.9;
    const double u = 400.0 * std::sin(30.0 * t);  // any input: the observer must not care
    ObserverInput in{x2, f, g, theta, u, 0.0, 0.0, 0.0};
    const double est = ndo->Estimate(in);
    if (at_tau != at_tau && t >= 1.0 / kappa) at_tau = est;
    ndo->Advance(in, dt);
    x2 += dt * (f * theta + g * u + d);
    t += dt;
  }
  const double expected = d * (1.0 - std::exp(-1.0));
  EXPECT_NEAR(at_tau, expected, 0.10 * expected);
  ObserverInput last{x2, -3.0 * x2, 0.05, 0.9, 0.0, 0.0, 0.0, 0.0};
  EXPECT_NEAR(ndo->Estimate(last), d, 0.01 * d);
}

TEST(Ndo, TracksASlowDisturbanceWithTheFirstOrderLagOfKappa) {
  const double kappa = 20.0, dt = 1e-5, w = 2.0;  // ω ≪ κ
  auto ndo = MakeNdo({kappa});
  ndo->Reset();
  double x2 = 0.0, t = 0.0, max_err = 0.0;
  while (t < 3.0) {
    const double d = 50.0 * std::sin(w * t);
    ObserverInput in{x2, 0.0, 0.05, 1.0, 100.0, 0.0, 0.0, 0.0};
    const double est = ndo->Estimate(in);
    if (t > 1.0) max_err = std::max(max_err, std::abs(est - d));
    ndo->Advance(in, dt);
    x2 += dt * (0.05 * 100.0 + d);
    t += dt;
  }
  // First-order lag at ω/κ = 0.1: |error| ≤ |1 − κ/(κ + jω)| · 50 ≈ 5.0.
  EXPECT_LT(max_err, 50.0 * w / std::hypot(kappa, w) * 1.1);
}

// The sliding variable the RBF learns from: s' = −ρ1 s + D − D̂ (the controller cancels the rest).
struct RbfRun {
  double rms_first = 0, rms_last = 0, max_weight = 0;
};
RbfRun RunRbfOnSmoothDisturbance(double seconds) {
  RbfDef def;
  auto rbf = MakeRbfObserver(def);
  rbf->Reset();
  const double dt = 1e-5, rho1 = 35.0;
  double s = 0.0, t = 0.0, sum_first = 0, sum_last = 0;
  long n_first = 0, n_last = 0;
  RbfRun out;
  while (t < seconds) {
    const double d = 40.0 + 60.0 * std::sin(2.0 * std::numbers::pi * 1.0 * t);
    const double e1 = 1e-4 * std::sin(5.0 * t), e2 = s;
    ObserverInput in{0.0, 0.0, 0.05, 1.0, 0.0, e1, e2, s};
    const double err = d - rbf->Estimate(in);
    if (t < 1.0) {
      sum_first += err * err;
      ++n_first;
    } else if (t > seconds - 1.0) {
      sum_last += err * err;
      ++n_last;
    }
    rbf->Advance(in, dt);
    out.max_weight = std::max(out.max_weight, RbfWeights(*rbf)->cwiseAbs().maxCoeff());
    s += dt * (-rho1 * s + err);
    t += dt;
  }
  out.rms_first = std::sqrt(sum_first / n_first);
  out.rms_last = std::sqrt(sum_last / n_last);
  return out;
}

TEST(RbfObserver, ReducesItsEstimationErrorOnASmoothDisturbance) {
  const RbfRun r = RunRbfOnSmoothDisturbance(5.0);
  // Measured: 2.57 in the first second, 0.65 in the last (D has amplitude 60 around 40).
  EXPECT_LT(r.rms_last, 0.35 * r.rms_first) << r.rms_first << " -> " << r.rms_last;
  EXPECT_LT(r.rms_last, 0.02 * 60.0);
}

TEST(RbfObserver, KeepsItsWeightsBoundedOverALongRun) {
  const RbfRun short_run = RunRbfOnSmoothDisturbance(5.0);
  const RbfRun long_run = RunRbfOnSmoothDisturbance(30.0);
  // σ-modification: the weights settle, they do not keep growing with time.
  EXPECT_LT(long_run.max_weight, 1.5 * short_run.max_weight);
  EXPECT_TRUE(std::isfinite(long_run.max_weight));
}

}  // namespace
}  // namespace brakelab
