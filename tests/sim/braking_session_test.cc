// BrakingSession (sim/run.h): the quarter car's run stepped one control period at a time
// is RunBraking's run, and ExternalBrake's commands reach the plant as a built-in controller's.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "brakelab/controller/baselines.h"
#include "brakelab/controller/basic_controllers.h"
#include "brakelab/sim/metrics.h"
#include "brakelab/sim/run.h"
#include "brakelab/tests/support/braking_fixture.h"
#include "brakelab/vehicle/analytic_plant.h"

namespace brakelab {
namespace {

constexpr double kStep = 1e-4;
constexpr double kControlPeriod = 1e-3;  // 10 physics steps per Step

ControlLoopDef LoopDef() {
  ControlLoopDef d;
  d.physics_step_s = kStep;
  d.control_period_s = kControlPeriod;
  return d;
}

std::unique_ptr<BrakeController> Pid() { return MakePid({}); }

void ExpectSameRun(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(HashTrace(a.trace), HashTrace(b.trace));
  EXPECT_EQ(a.trace.rows(), b.trace.rows());
  std::string which;
  EXPECT_TRUE(SameMetrics(a.summary, b.summary, &which)) << which;
}

TEST(BrakingSession, SteppedPeriodByPeriodGivesRunBrakingsRunBitForBit) {
  const Road road = testing::PresetRoad();
  AnalyticPlant plant_a({}, road, kStep), plant_b({}, road, kStep);
  ControlLoop loop_a(Pid(), LoopDef()), loop_b(Pid(), LoopDef());
  const RunResult whole = RunBraking(plant_a, loop_a, road, RunDef{});
  BrakingSession session(plant_b, loop_b, road, RunDef{});
  while (!session.done()) session.Step();
  ExpectSameRun(whole, session.result());
  EXPECT_TRUE(whole.summary.stopped);
}

TEST(BrakingSession, EachStepAdvancesOneControlPeriodUntilTheStop) {
  const Road road = testing::PresetRoad();
  AnalyticPlant plant({}, road, kStep);
  ControlLoop loop(MakeConstantBrake({1000.0}), LoopDef());
  BrakingSession session(plant, loop, road, RunDef{});
  long steps = 0;
  while (!session.done()) {
    const double t0 = session.state().t_s;
    session.Step();
    ++steps;
    if (!session.done()) {
      EXPECT_NEAR(session.state().t_s - t0, kControlPeriod, 1e-12);
    }
  }
  // The last period may end early, at the stop: the physics steps add up to whole periods at most.
  const long physics = session.result().summary.physics_steps;
  EXPECT_EQ(steps, (physics + 9) / 10);
}

TEST(BrakingSession, MeasuresTheTrueWheelAndVehicleSpeedUnderTheOracle) {
  const Road road = testing::PresetRoad();
  AnalyticPlant plant({}, road, kStep);
  ControlLoop loop(MakeConstantBrake({1000.0}), LoopDef());
  BrakingSession session(plant, loop, road, RunDef{});
  for (int k = 0; k < 50; ++k) {
    const PlantState& s = session.state();
    const BrakeMeasurement& m = session.measurement();
    EXPECT_EQ(m.t_s, s.t_s);
    EXPECT_EQ(m.omega_radps, s.omega_radps);
    EXPECT_EQ(m.v_mps, s.v_mps);
    EXPECT_EQ(m.slip_ref, 0.1);  // the default step reference λd
    // The actuator's torque: the brake held over the last period (no lag, no rate limit).
    EXPECT_EQ(m.brake_torque_nm, k == 0 ? 0.0 : 1000.0);
    session.Step();
  }
}

TEST(BrakingSession, AnExternalCommandBrakesAsTheConstantControllerWithTheSameTorque) {
  const Road road = testing::PresetRoad();
  AnalyticPlant plant_a({}, road, kStep), plant_b({}, road, kStep);
  ControlLoop constant(MakeConstantBrake({1234.5}), LoopDef());
  auto owned = std::make_unique<ExternalBrake>();
  ExternalBrake& external = *owned;
  ControlLoop loop(std::move(owned), LoopDef());
  const RunResult reference = RunBraking(plant_a, constant, road, RunDef{});
  BrakingSession session(plant_b, loop, road, RunDef{});
  while (!session.done()) {
    external.Command(1234.5);
    session.Step();
  }
  RunResult r = session.TakeResult();
  EXPECT_EQ(r.summary.controller, "external");
  r.summary.controller = reference.summary.controller;
  ExpectSameRun(reference, r);
}

TEST(BrakingSession, AccumulatesTheSlipErrorWhoseRmsTheSummaryReports) {
  const Road road = testing::PresetRoad();
  AnalyticPlant plant({}, road, kStep);
  ControlLoop loop(Pid(), LoopDef());
  BrakingSession session(plant, loop, road, RunDef{});
  while (!session.done()) session.Step();
  const RunSummary& s = session.result().summary;
  ASSERT_GT(s.metrics_window_s, 1.0);
  EXPECT_NEAR(session.slip_error_sq_s(), s.slip_rms_error * s.slip_rms_error * s.metrics_window_s,
              1e-12 * session.slip_error_sq_s());
}

TEST(BrakingSession, RefusesAStepAfterTheStopAndAResultBeforeIt) {
  const Road road = testing::PresetRoad();
  AnalyticPlant plant({}, road, kStep);
  ControlLoop loop(MakeConstantBrake({1000.0}), LoopDef());
  BrakingSession session(plant, loop, road, RunDef{});
  EXPECT_THROW(session.result(), std::logic_error);
  while (!session.done()) session.Step();
  EXPECT_THROW(session.Step(), std::logic_error);
  session.TakeResult();
  EXPECT_THROW(session.TakeResult(), std::logic_error);
}

// A plant whose wheel turns backwards once t passes 0.1 s: the guard fails that step.
class BackwardsPlant final : public Plant {
 public:
  BackwardsPlant() : inner_({}, testing::PresetRoad(), kStep) {}
  void Advance(double tb) override { inner_.Advance(tb); }
  PlantState State() const override {
    PlantState s = inner_.State();
    if (s.t_s > 0.1) s.omega_radps = -5.0;
    return s;
  }
  PlantLedger Ledger() const override { return inner_.Ledger(); }
  double step_s() const override { return inner_.step_s(); }
  std::string Name() const override { return "faulty"; }

 private:
  AnalyticPlant inner_;
};

TEST(BrakingSession, RefusesToStepOnAfterAStepFailedAGuardNamingTheFailure) {
  BackwardsPlant plant;
  ControlLoop loop(MakeConstantBrake({1000.0}), LoopDef());
  BrakingSession session(plant, loop, testing::PresetRoad(), RunDef{});
  EXPECT_THROW(
      {
        while (!session.done()) session.Step();
      },
      std::runtime_error);
  try {
    session.Step();
    FAIL() << "stepped on";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("spins backwards"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(session.done());
}

}  // namespace
}  // namespace brakelab
