// The analytic car's adaptive step (sim.analytic_car_step = "adaptive", docs/design.md §9, "Step
// control in the analytic car") against its fine reference ("fixed": RK4 at physics_step_s /
// wheel_substeps = 1e-4 s) on cars drawn at random with a fixed seed: surfaces, θ, speeds,
// split-μ, a constant steer, the ABS or locked wheels, both load-transfer models. The two runs
// are the same scene, so they must agree to the adaptive scheme's stated accuracy at every trace
// row, and in the summary. BRAKELAB_CAR_STEP_CASES=N draws N cases instead of the CI size.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "brakelab/config/scene_loader.h"
#include "brakelab/tests/support/scene_run.h"
#include "brakelab/tire/burckhardt_tire.h"

namespace brakelab {
namespace {

std::vector<std::string> DrawStop(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  std::vector<std::string> o;
  auto set = [&](const std::string& key, double value) {
    std::ostringstream os;
    os.precision(17);
    os << key << "=" << value;
    o.push_back(os.str());
  };
  const auto& surfaces = BurckhardtPresetNames();
  auto pick = [&] {
    return surfaces[static_cast<size_t>(u(rng) * surfaces.size()) % surfaces.size()];
  };
  o.push_back("road.surface=\"" + pick() + "\"");
  if (u(rng) < 0.3) {
    o.push_back("road.left_surface=\"" + pick() + "\"");
    o.push_back("road.right_surface=\"" + pick() + "\"");
  }
  set("tire.theta", in(0.5, 1.0));
  set("vehicle.initial_speed_mps", in(10.0, 40.0));
  set("vehicle.cg_height_m", in(0.4, 0.7));
  if (u(rng) < 0.4) {
    o.push_back("steering.type=\"constant\"");
    set("steering.angle_deg", in(-3.0, 3.0));
  }
  if (u(rng) < 0.25) o.push_back("controller.type=\"lock\"");
  if (u(rng) < 0.25) o.push_back("vehicle.load_transfer=\"quasi_static\"");
  set("sim.max_time_s", 4.0);
  return o;
}

int Cases() {
  const char* env = std::getenv("BRAKELAB_CAR_STEP_CASES");
  return env ? std::max(1, std::atoi(env)) : 10;
}

RunResult RunWith(std::vector<std::string> overrides, const char* scheme) {
  overrides.push_back("sim.plant=\"analytic\"");
  overrides.push_back(std::string("sim.analytic_car_step=\"") + scheme + "\"");
  return testing::RunCarScene(
      LoadScene(BRAKELAB_SOURCE_DIR "/scenes/car_dry_100kmh.toml", overrides));
}

TEST(AnalyticCarStep, AgreesWithTheFineReferenceAtEveryRowOnRandomlyDrawnStops) {
  // Largest gaps measured over 200 draws (BRAKELAB_CAR_STEP_CASES=200, this seed; the test prints
  // them): position 6.8 mm, speed 8.9 mm/s, yaw 0.0015° per degree of spin, pitch 0.063°, stopping
  // distance 1.0e-4 of it. A car that spins on split-μ under the ABS passes through discrete
  // events (a controller's switching, the slip-speed floor) whose timing a rounding difference
  // shifts: the fine reference at 1e-4, 5e-5 and 2.5e-5 s differs among itself by 0.012° in 330°
  // of spin, the adaptive step by 0.5° (0.15 %), so the yaw bound is relative to the spin.
  constexpr double kPositionM = 0.02, kSpeedMps = 0.02, kPitchDeg = 0.15;
  constexpr double kYawDeg = 0.05, kYawOfSpin = 0.003;
  constexpr double kDistance = 3e-4;  // of the stopping distance
  std::mt19937_64 rng(20261219);
  double gap_pos = 0.0, gap_v = 0.0, gap_yaw = 0.0, gap_pitch = 0.0, gap_dist = 0.0;
  for (int c = 0; c < Cases(); ++c) {
    const std::vector<std::string> draw = DrawStop(rng);
    std::string what;
    for (const auto& s : draw) what += s + " ";
    SCOPED_TRACE(what);
    const RunResult fine = RunWith(draw, "fixed");
    const RunResult fast = RunWith(draw, "adaptive");
    ASSERT_EQ(fine.summary.end_reason, fast.summary.end_reason);
    EXPECT_EQ(fast.summary.wheel_locked, fine.summary.wheel_locked);
    const TraceTable& a = fine.trace;
    const TraceTable& b = fast.trace;
    // The stop row is interpolated between two periods: the runs may end one period apart.
    ASSERT_LE(std::max(a.rows(), b.rows()) - std::min(a.rows(), b.rows()), 1u);
    const size_t rows = std::min(a.rows(), b.rows()) - 1;
    const size_t x = a.Column("x_m"), y = a.Column("y_m"), v = a.Column("v_mps");
    const size_t yaw = a.Column("yaw_deg"), pitch = a.Column("pitch_deg");
    double pos = 0.0, dv = 0.0, dyaw = 0.0, dpitch = 0.0, spin = 0.0;
    for (size_t k = 0; k < rows; ++k) {
      spin = std::max(spin, std::abs(a.at(k, yaw)));
      pos = std::max(pos, std::hypot(b.at(k, x) - a.at(k, x), b.at(k, y) - a.at(k, y)));
      dv = std::max(dv, std::abs(b.at(k, v) - a.at(k, v)));
      dyaw = std::max(dyaw, std::abs(b.at(k, yaw) - a.at(k, yaw)));
      dpitch = std::max(dpitch, std::abs(b.at(k, pitch) - a.at(k, pitch)));
    }
    EXPECT_LE(pos, kPositionM);
    EXPECT_LE(dv, kSpeedMps);
    EXPECT_LE(dyaw, kYawDeg + kYawOfSpin * spin);
    EXPECT_LE(dpitch, kPitchDeg);
    gap_pos = std::max(gap_pos, pos);
    gap_v = std::max(gap_v, dv);
    gap_yaw = std::max(gap_yaw, dyaw / (1.0 + spin));
    gap_pitch = std::max(gap_pitch, dpitch);
    if (fine.summary.stopped) {
      const double d =
          std::abs(fast.summary.stopping_distance_m - fine.summary.stopping_distance_m) /
          fine.summary.stopping_distance_m;
      EXPECT_LE(d, kDistance);
      gap_dist = std::max(gap_dist, d);
    }
  }
  std::cout << "largest gaps over " << Cases() << " draws: position " << gap_pos << " m, speed "
            << gap_v << " m/s, yaw " << gap_yaw << " deg per (1 + spin in deg), pitch " << gap_pitch
            << " deg, stopping distance " << gap_dist << " of it\n";
}

}  // namespace
}  // namespace brakelab
