#include "brakelab/sim/run.h"

#include <gtest/gtest.h>

#include <cstring>
#include <iterator>
#include <span>

#include "brakelab/common/config_error.h"
#include "brakelab/sim/metrics.h"
#include "brakelab/tests/support/braking_fixture.h"
#include "brakelab/vehicle/analytic_plant.h"

namespace brakelab {
namespace {

using testing::Brake;
using testing::FreeRoll;
using testing::Which;

// The regulations' lock (docs/design.md §6, "Lock detection"): a wheel locked from the start
// counts only once the vehicle has been faster than 15 km/h with ωR < 0.05 v for over 0.1 s.
TEST(RunBraking, CountsALockAboveFifteenKilometresPerHour) {
  EXPECT_TRUE(Brake(Which::kAnalytic, MakeLockBrake({3000.0})).result.summary.wheel_locked);
}

TEST(RunBraking, DoesNotCountALockBelowFifteenKilometresPerHour) {
  QuarterCarDef car;
  car.initial_speed_mps = 14.0 / 3.6;
  const auto o = Brake(Which::kAnalytic, MakeLockBrake({3000.0}), car);
  EXPECT_FALSE(o.result.summary.wheel_locked);
  EXPECT_EQ(QuarterRows(o.result.trace).back().omega_radps,
            0.0);  // it did lock, below the threshold
}

TEST(RunBraking, DoesNotCountALockThatEndsWithinTheMinimumDuration) {
  // From 15 km/h + 0.5 m/s at the dry-asphalt lock decel (μ(1) g ≈ 7.4 m/s²) the threshold is
  // crossed within ~70 ms of a lock that starts at once: under the 0.1 s the rule asks for.
  QuarterCarDef car;
  car.initial_speed_mps = 15.0 / 3.6 + 0.5;
  EXPECT_FALSE(Brake(Which::kAnalytic, MakeLockBrake({3000.0}), car).result.summary.wheel_locked);
  RunDef shorter;
  shorter.lock.min_duration_s = 0.02;
  EXPECT_TRUE(
      Brake(Which::kAnalytic, MakeLockBrake({3000.0}), car, testing::PresetRoad(), 1e-4, shorter)
          .result.summary.wheel_locked);
}

TEST(RunBraking, InterpolatesTheStopSpeedCrossingExactly) {
  const auto o = Brake(Which::kAnalytic, MakeConstantBrake({1000.0}));
  ASSERT_TRUE(o.result.summary.stopped);
  EXPECT_NEAR(QuarterRows(o.result.trace).back().v_mps, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(QuarterRows(o.result.trace).back().t_s, o.result.summary.stopping_time_s);
}

TEST(RunBraking, SamplesTheTraceAtTheOutputPeriod) {
  const auto o = Brake(Which::kAnalytic, MakeConstantBrake({1000.0}));
  const std::vector<TraceRow> tr = QuarterRows(o.result.trace);
  ASSERT_GT(tr.size(), 3u);
  EXPECT_NEAR(tr[2].t_s - tr[1].t_s, 1e-3, 1e-12);
}

TEST(RunBraking, StopsAtMaxTimeWhenTheVehicleDoesNotStop) {
  const auto o = FreeRoll(Which::kAnalytic, 0.5);
  EXPECT_FALSE(o.result.summary.stopped);
  EXPECT_NEAR(o.result.summary.stopping_time_s, 0.5, 1e-9);
}

TEST(RunBraking, ReportsDistanceRatioAgainstTheIdealStop) {
  const auto o = Brake(Which::kAnalytic, MakeConstantBrake({1000.0}));
  const auto& s = o.result.summary;
  EXPECT_DOUBLE_EQ(s.distance_ratio, s.stopping_distance_m / s.ideal_distance_m);
  EXPECT_GT(s.distance_ratio, 1.0);  // nothing beats the physical limit
}

TEST(RunBraking, HashesIdenticalTracesEquallyAndDifferentTracesDifferently) {
  const auto a = Brake(Which::kAnalytic, MakeConstantBrake({1000.0}));
  const auto b = Brake(Which::kAnalytic, MakeConstantBrake({1000.0}));
  const auto c = Brake(Which::kAnalytic, MakeConstantBrake({1000.000001}));
  EXPECT_EQ(HashTrace(a.result.trace), HashTrace(b.result.trace));
  EXPECT_NE(HashTrace(a.result.trace), HashTrace(c.result.trace));
}

// A TraceSink that records what it is given.
class RecordingSink final : public TraceSink {
 public:
  void Columns(const std::vector<std::string>& names) override { columns = names; }
  void Row(std::span<const double> values) override {
    rows.emplace_back(values.begin(), values.end());
  }
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};

// The same run twice, on fresh plants: rows kept in the result, then handed to a sink.
struct KeptAndStreamed {
  RunResult kept, streamed;
  RecordingSink sink;
};
void RunBoth(const RunDef& run, KeptAndStreamed& out) {
  for (RunResult* r : {&out.kept, &out.streamed}) {
    AnalyticPlant plant({}, testing::PresetRoad(), 1e-4);
    ControlLoopDef cd;
    cd.physics_step_s = 1e-4;
    cd.control_period_s = 1e-3;
    ControlLoop loop(MakeConstantBrake({1000.0}), cd);
    *r = RunBraking(plant, loop, testing::PresetRoad(), run,
                    r == &out.streamed ? &out.sink : nullptr);
  }
}

void ExpectSinkGotTheKeptTrace(const KeptAndStreamed& o) {
  ASSERT_EQ(o.sink.columns.size(), std::size(kTraceColumns));
  for (size_t c = 0; c < o.sink.columns.size(); ++c)
    EXPECT_EQ(o.sink.columns[c], kTraceColumns[c].name);
  EXPECT_TRUE(o.streamed.trace.values.empty());  // nothing kept
  ASSERT_EQ(o.sink.rows.size(), o.kept.trace.rows());
  for (size_t r = 0; r < o.kept.trace.rows(); ++r) {
    for (size_t c = 0; c < std::size(kTraceColumns); ++c) {
      const double a = o.kept.trace.at(r, c), b = o.sink.rows[r][c];
      ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "row " << r << " " << kTraceColumns[c].name;
    }
  }
  std::string which;
  EXPECT_TRUE(SameMetrics(o.kept.summary, o.streamed.summary, &which)) << which;
}

TEST(RunBraking, HandsASinkEveryRowItWouldKeepBitForBitAndKeepsNone) {
  KeptAndStreamed o;
  RunBoth(RunDef{}, o);
  ASSERT_TRUE(o.kept.summary.stopped);  // the last row is the interpolated stop
  ExpectSinkGotTheKeptTrace(o);
}

TEST(RunBraking, HandsASinkTheLastStepOfARunEndedByMaxTime) {
  RunDef run;
  run.max_time_s = 0.25;       // does not stop: the last step's row is added after the loop ...
  run.output_period_s = 3e-4;  // ... off the output grid
  KeptAndStreamed o;
  RunBoth(run, o);
  ASSERT_FALSE(o.kept.summary.stopped);
  ExpectSinkGotTheKeptTrace(o);
  EXPECT_NEAR(o.sink.rows.back()[0], 0.25, 1e-9);
}

// A plant that reports a state no braking run can reach once t passes 0.1 s: the guards must
// turn it into a failed run, not a result.
enum class Fault { kBackwardsSpin, kEnergyRise };
class FaultyPlant final : public Plant {
 public:
  FaultyPlant(Fault fault) : fault_(fault), inner_({}, testing::PresetRoad(), 1e-4) {}
  void Advance(double tb) override { inner_.Advance(tb); }
  PlantState State() const override {
    PlantState s = inner_.State();
    if (fault_ == Fault::kBackwardsSpin && s.t_s > 0.1) s.omega_radps = -5.0;
    return s;
  }
  PlantLedger Ledger() const override {
    PlantLedger l = inner_.Ledger();
    if (fault_ == Fault::kEnergyRise && inner_.State().t_s > 0.1) l.mechanical_energy_j *= 1.5;
    return l;
  }
  double step_s() const override { return inner_.step_s(); }
  std::string Name() const override { return "faulty"; }

 private:
  Fault fault_;
  AnalyticPlant inner_;
};

std::string GuardMessage(Fault fault) {
  FaultyPlant plant(fault);
  ControlLoopDef cd;
  cd.physics_step_s = 1e-4;
  cd.control_period_s = 1e-4;
  ControlLoop loop(MakeConstantBrake({1000.0}), cd);
  try {
    RunBraking(plant, loop, testing::PresetRoad(), RunDef{});
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(RunBraking, FailsARunWhoseBrakedWheelSpinsBackwardsNamingTheTime) {
  const std::string m = GuardMessage(Fault::kBackwardsSpin);
  EXPECT_NE(m.find("spins backwards"), std::string::npos) << m;
  EXPECT_NE(m.find("at t = 0.1"), std::string::npos) << m;
}

TEST(RunBraking, FailsARunWhoseMechanicalEnergyRisesWithoutASource) {
  const std::string m = GuardMessage(Fault::kEnergyRise);
  EXPECT_NE(m.find("mechanical energy rose"), std::string::npos) << m;
}

TEST(StepStability, RefusesAStepBeyondTheWheelLoopsExplicitLimitAndNamesTheBound) {
  const Road road = testing::PresetRoad();
  // The paper's wheel at 1e-4 s: k = 3351.6 · 30.19 · 0.33² / (0.65 · 1) = 16 950 1/s, h k = 1.7.
  EXPECT_NO_THROW(ValidateStepStability(342 * 9.8, 0.65, 0.33, 1.0, road, 1e-4));
  // A 1e-3 kg·m² wheel: k = 1.1e7 1/s, the limit 2.5e-7 s.
  try {
    ValidateStepStability(342 * 9.8, 1e-3, 0.33, 1.0, road, 1e-4);
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sim.physics_step_s");
    EXPECT_NE(e.expected().find("at most 2.5"), std::string::npos) << e.expected();
  }
}

}  // namespace
}  // namespace brakelab
