#include "brakelab/controller/control_loop.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "brakelab/common/config_error.h"
#include "brakelab/controller/basic_controllers.h"

namespace brakelab {
namespace {

// Records the times it was asked, and commands t in N·m so the hold is visible.
class ClockController final : public BrakeController {
 public:
  explicit ClockController(std::vector<double>* calls) : calls_(calls) {}
  void Reset() override { calls_->clear(); }
  double Compute(const BrakeMeasurement& m, double) override {
    calls_->push_back(m.t_s);
    return 1000.0 * m.t_s;
  }
  std::string Name() const override { return "clock"; }

 private:
  std::vector<double>* calls_;
};

TEST(ControlLoop, CallsTheControllerOncePerControlPeriodAndHoldsItsCommand) {
  std::vector<double> calls;
  ControlLoopDef def;
  def.physics_step_s = 1e-4;
  def.control_period_s = 1e-3;
  ControlLoop loop(std::make_unique<ClockController>(&calls), def);
  loop.Reset();
  std::vector<double> torques;
  for (int i = 0; i < 25; ++i) {
    BrakeMeasurement m;
    m.t_s = i * 1e-4;
    torques.push_back(loop.Advance(m));
  }
  ASSERT_EQ(calls.size(), 3u);  // steps 0, 10, 20
  EXPECT_DOUBLE_EQ(calls[1], 10 * 1e-4);
  EXPECT_DOUBLE_EQ(torques[9], torques[0]);  // held through the period
  EXPECT_DOUBLE_EQ(torques[19], torques[10]);
  EXPECT_GT(torques[10], torques[9]);
}

// Commands a fixed torque.
class FixedController final : public BrakeController {
 public:
  void Reset() override {}
  double Compute(const BrakeMeasurement&, double) override { return 400.0; }
  std::string Name() const override { return "fixed"; }
};

// A 400 N·m controller's loop with the ECU's J = 0.7 kg·m², and a wheel at 20 m/s at its ratio
// before a release (`braked`, slip 0.1), spun up halfway back after it (`spun`) or rolling free
// (`far`).
struct ReapplyCase {
  ControlLoop loop{std::make_unique<FixedController>(), [] {
                     ControlLoopDef def;
                     def.physics_step_s = def.control_period_s = 1e-3;
                     def.wheel_inertia_kgm2 = 0.7;
                     return def;
                   }()};
  // Braked at slip 0.1, then spun up halfway back (spun) or all the way (far).
  BrakeMeasurement braked = At(0.9 * 20.0 / 0.33), spun = At(0.95 * 20.0 / 0.33),
                   far = At(20.0 / 0.33);
  // T₀ + J (ω − r₀ v)/τr for the wheel spun up halfway: 665 N·m, below the cap of 2 T₀.
  double servo_nm =
      400.0 + 0.7 * (spun.omega_radps - braked.omega_radps) / ControlLoop::kReapplyTime_s;
  static BrakeMeasurement At(double omega_radps) {
    BrakeMeasurement m;
    m.v_mps = 20.0;
    m.omega_radps = omega_radps;
    return m;
  }
};

TEST(ControlLoop, ReappliesItsTorqueWithAServoBackToTheSpeedRatioBeforeTheRelease) {
  // T = T₀ + J (ω − r₀ v)/τr: a wheel still spinning faster than its ratio before the release
  // gets more than T₀, one back at it gets T₀, and the controller stays paused until then.
  ReapplyCase c;
  c.loop.Reset();
  EXPECT_FALSE(c.loop.Prepare(c.braked));
  EXPECT_DOUBLE_EQ(c.loop.Advance(c.braked), 400.0);
  c.loop.Release(true);
  EXPECT_TRUE(c.loop.Prepare(c.braked));
  EXPECT_DOUBLE_EQ(c.loop.Advance(c.braked), 0.0);
  c.loop.Release(false);
  EXPECT_TRUE(c.loop.Prepare(c.spun));
  EXPECT_NEAR(c.loop.Advance(c.spun), c.servo_nm, 1e-9);
  EXPECT_FALSE(c.loop.Prepare(c.braked));  // back at its ratio: the controller resumes
}

TEST(ControlLoop, ReappliesAWheelThatSpunUpFarWithAtMostTwiceItsTorqueBeforeTheRelease) {
  // The servo would give 400 + 0.7 · 6.06 / 0.008 = 930 N·m: more than a hydraulic caliper can
  // deliver before the wheel has passed its ratio.
  ReapplyCase c;
  c.loop.Reset();
  c.loop.Prepare(c.braked);
  c.loop.Advance(c.braked);
  c.loop.Release(true);
  c.loop.Prepare(c.far);
  c.loop.Advance(c.far);
  c.loop.Release(false);
  EXPECT_TRUE(c.loop.Prepare(c.far));
  EXPECT_DOUBLE_EQ(c.loop.Advance(c.far), ControlLoop::kMaxReapplyFactor * 400.0);
}

TEST(ControlLoop, KeepsTheTorqueBeforeTheFirstReleaseWhenAnotherComesDuringTheReapply) {
  ReapplyCase c;
  c.loop.Reset();
  c.loop.Prepare(c.braked);
  c.loop.Advance(c.braked);
  for (int release = 0; release < 2; ++release) {
    c.loop.Release(true);
    c.loop.Prepare(c.spun);
    c.loop.Advance(c.spun);
    c.loop.Release(false);
    EXPECT_TRUE(c.loop.Prepare(c.spun));  // still re-applying
    EXPECT_NEAR(c.loop.Advance(c.spun), c.servo_nm, 1e-9) << release;
  }
}

TEST(ControlLoop, EmptiesAHydraulicCaliperForARelease) {
  // A release opens the outlet and keeps it open: the caliper empties to nothing. Through the
  // pressure controller it would stop within its band of zero (1 bar, 25 N·m), more than the
  // speed estimator lets a wheel it takes for the ground speed carry.
  ControlLoopDef def;
  def.actuator.type = BrakeType::kHydraulic;
  ControlLoop loop(std::make_unique<FixedController>(), def);
  loop.Reset();
  BrakeMeasurement m;
  m.v_mps = 20.0;
  m.omega_radps = 0.9 * 20.0 / 0.33;
  for (int i = 0; i < 3000; ++i) loop.Advance(m);  // 0.3 s: the caliper at 400 N·m
  ASSERT_NEAR(loop.torque_nm(), 400.0, 30.0);
  loop.Release(true);
  for (int i = 0; i < 3000; ++i) loop.Advance(m);  // 0.3 s: ten outlet time constants
  EXPECT_LT(loop.torque_nm(), 0.1);
}

TEST(ControlLoop, RefusesAControlPeriodThatIsNotAWholeNumberOfPhysicsSteps) {
  EXPECT_THROW(StepsPerControlPeriod(1.5e-4, 1e-4), ConfigError);
  EXPECT_THROW(StepsPerControlPeriod(0.5e-4, 1e-4), ConfigError);
  EXPECT_EQ(StepsPerControlPeriod(1e-3, 1e-4), 10);
}

TEST(ControlLoop, RefusesAControlPeriodOfMoreThanAMillionPhysicsSteps) {
  // Found by the fuzzer: 1e37 steps per period overflowed the int conversion (UB).
  EXPECT_THROW(StepsPerControlPeriod(1e33, 1e-4), ConfigError);
  EXPECT_THROW(StepsPerControlPeriod(1.0, 1e-300), ConfigError);
  EXPECT_EQ(StepsPerControlPeriod(100.0, 1e-4), 1000000);
}

TEST(ControlLoop, PassesTheDeliveredTorqueBackToTheController) {
  class Echo final : public BrakeController {
   public:
    void Reset() override {}
    double Compute(const BrakeMeasurement& m, double) override {
      seen = m.brake_torque_nm;
      return 500.0;
    }
    std::string Name() const override { return "echo"; }
    double seen = -1.0;
  };
  auto echo = std::make_unique<Echo>();
  Echo* raw = echo.get();
  ControlLoop loop(std::move(echo), ControlLoopDef{});
  loop.Reset();
  loop.Advance({});
  EXPECT_EQ(raw->seen, 0.0);
  loop.Advance({});
  EXPECT_EQ(raw->seen, 500.0);
}

TEST(BasicControllers, RampRisesLinearlyThenHolds) {
  auto ramp = MakeRampBrake({1000.0, 2000.0});
  BrakeMeasurement m;
  m.t_s = 0.25;
  EXPECT_DOUBLE_EQ(ramp->Compute(m, 1e-4), 500.0);
  m.t_s = 2.0;
  EXPECT_DOUBLE_EQ(ramp->Compute(m, 1e-4), 1000.0);
}

}  // namespace
}  // namespace brakelab
