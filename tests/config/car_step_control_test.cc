// The analytic car's step schemes (sim.analytic_car_step = "exponential", the default, and
// "adaptive" RK4; docs/design.md §9, "Step control in the analytic car") against their fine
// reference ("fixed": RK4 at physics_step_s / wheel_substeps = 1e-4 s) on cars drawn at random
// with a fixed seed: surfaces, θ, speeds, split-μ, a constant steer, the ABS or locked wheels,
// both load-transfer models. The runs are the same scene, so they must agree to each scheme's
// stated accuracy at every trace row, and in the summary. BRAKELAB_CAR_STEP_CASES=N draws N
// cases instead of the CI size; BRAKELAB_CAR_STEP_VERBOSE=1 prints each draw's gaps.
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

RunResult RunWith(std::vector<std::string> overrides, const char* scheme, int substeps = 10) {
  overrides.push_back("sim.plant=\"analytic\"");
  overrides.push_back(std::string("sim.analytic_car_step=\"") + scheme + "\"");
  overrides.push_back("sim.wheel_substeps=" + std::to_string(substeps));
  return testing::RunCarScene(
      LoadScene(BRAKELAB_SOURCE_DIR "/scenes/car_dry_100kmh.toml", overrides));
}

// The largest gaps between two runs of one draw, over their rows up to `rows`.
struct Gaps {
  double position_m = 0.0, speed_mps = 0.0, yaw_deg = 0.0, pitch_deg = 0.0, spin_deg = 0.0;
};
Gaps GapsOver(const TraceTable& a, const TraceTable& b, size_t rows) {
  const size_t x = a.Column("x_m"), y = a.Column("y_m"), v = a.Column("v_mps");
  const size_t yaw = a.Column("yaw_deg"), pitch = a.Column("pitch_deg");
  Gaps g;
  for (size_t k = 0; k < rows; ++k) {
    g.spin_deg = std::max(g.spin_deg, std::abs(a.at(k, yaw)));
    g.position_m =
        std::max(g.position_m, std::hypot(b.at(k, x) - a.at(k, x), b.at(k, y) - a.at(k, y)));
    g.speed_mps = std::max(g.speed_mps, std::abs(b.at(k, v) - a.at(k, v)));
    g.yaw_deg = std::max(g.yaw_deg, std::abs(b.at(k, yaw) - a.at(k, yaw)));
    g.pitch_deg = std::max(g.pitch_deg, std::abs(b.at(k, pitch) - a.at(k, pitch)));
  }
  return g;
}

// The rows over which the fine reference agrees with itself at half its step to a quarter of
// the tolerances below: past them a run passes through discrete events (a controller's
// switching, the slip-speed floor, a car creeping to rest sideways) whose timing any difference
// shifts, and no scheme can be held closer to the reference than the reference is to itself.
size_t ConditionedRows(const TraceTable& fine, const TraceTable& finer, double position_m,
                       double speed_mps) {
  const size_t rows = std::min(fine.rows(), finer.rows()) - 1;
  const size_t x = fine.Column("x_m"), y = fine.Column("y_m"), v = fine.Column("v_mps");
  for (size_t k = 0; k < rows; ++k) {
    const double dp = std::hypot(finer.at(k, x) - fine.at(k, x), finer.at(k, y) - fine.at(k, y));
    const double dv = std::abs(finer.at(k, v) - fine.at(k, v));
    if (dp > position_m / 4 || dv > speed_mps / 4) return k;
  }
  return rows;
}

// How close a scheme is held to the fine reference.
struct Tolerances {
  double position_m, speed_mps, pitch_deg, yaw_deg;
  double yaw_of_spin;  // per degree of spin, added to yaw_deg
  double distance;     // of the stopping distance
  size_t stop_rows;    // how many periods apart the runs may end
};

void ExpectAgreementWithTheFineReference(const char* scheme, const Tolerances& tol) {
  // Largest gaps measured over 200 draws (BRAKELAB_CAR_STEP_CASES=200, this seed; the test prints
  // them) are in docs/design.md §9, "Step control in the analytic car". A car that spins on
  // split-μ under the ABS passes through discrete events whose timing a rounding difference
  // shifts: the fine reference at 1e-4, 5e-5 and 2.5e-5 s differs among itself by 0.012° in 330°
  // of spin, so the yaw bound is relative to the spin. Where the fine reference does not agree
  // with itself at half its step (ConditionedRows), the rows past that point are not compared
  // and the stopping distance is held to the reference's own spread.
  const double kPositionM = tol.position_m, kSpeedMps = tol.speed_mps, kPitchDeg = tol.pitch_deg;
  const double kYawDeg = tol.yaw_deg, kYawOfSpin = tol.yaw_of_spin, kDistance = tol.distance;
  std::mt19937_64 rng(20261219);
  Gaps worst;
  double gap_dist = 0.0;
  int ill_conditioned = 0;
  size_t worst_rows = 0;
  for (int c = 0; c < Cases(); ++c) {
    const std::vector<std::string> draw = DrawStop(rng);
    std::string what;
    for (const auto& s : draw) what += s + " ";
    SCOPED_TRACE(what);
    const RunResult fine = RunWith(draw, "fixed");
    const RunResult finer = RunWith(draw, "fixed", 20);
    const RunResult fast = RunWith(draw, scheme);
    const size_t rows = ConditionedRows(fine.trace, finer.trace, kPositionM, kSpeedMps);
    const bool conditioned = rows + 1 >= std::min(fine.trace.rows(), finer.trace.rows()) &&
                             fine.summary.end_reason == finer.summary.end_reason;
    if (conditioned) {
      ASSERT_EQ(fine.summary.end_reason, fast.summary.end_reason);
      EXPECT_EQ(fast.summary.wheel_locked, fine.summary.wheel_locked);
      // The stop row is interpolated between two periods: the runs end tol.stop_rows apart.
      const size_t a = fine.trace.rows(), b = fast.trace.rows();
      ASSERT_LE(std::max(a, b) - std::min(a, b), tol.stop_rows);
      worst_rows = std::max(worst_rows, std::max(a, b) - std::min(a, b));
    } else {
      ++ill_conditioned;
    }
    const Gaps g = GapsOver(fine.trace, fast.trace, std::min(rows, fast.trace.rows() - 1));
    EXPECT_LE(g.position_m, kPositionM);
    EXPECT_LE(g.speed_mps, kSpeedMps);
    EXPECT_LE(g.yaw_deg, kYawDeg + kYawOfSpin * g.spin_deg);
    EXPECT_LE(g.pitch_deg, kPitchDeg);
    if (std::getenv("BRAKELAB_CAR_STEP_VERBOSE")) {
      std::cout << what << " -> speed " << g.speed_mps << " pos " << g.position_m << " pitch "
                << g.pitch_deg << "\n";
    }
    worst.position_m = std::max(worst.position_m, g.position_m);
    worst.speed_mps = std::max(worst.speed_mps, g.speed_mps);
    worst.yaw_deg = std::max(worst.yaw_deg, g.yaw_deg / (1.0 + g.spin_deg));
    worst.pitch_deg = std::max(worst.pitch_deg, g.pitch_deg);
    if (fine.summary.stopped && fast.summary.stopped) {
      const double d0 = fine.summary.stopping_distance_m;
      const double spread = std::abs(finer.summary.stopping_distance_m - d0) / d0;
      const double d = std::abs(fast.summary.stopping_distance_m - d0) / d0;
      EXPECT_LE(d, kDistance + 2.0 * spread);
      if (conditioned) gap_dist = std::max(gap_dist, d);
    }
  }
  // The reference disagrees with itself on 2 of the 200 draws of this seed: a rule that let many
  // draws through unchecked would test nothing.
  EXPECT_LE(ill_conditioned, 1 + Cases() / 50);
  std::cout << scheme << ": largest gaps over " << Cases() << " draws (" << ill_conditioned
            << " compared only where the reference agrees with itself): position "
            << worst.position_m << " m, speed " << worst.speed_mps << " m/s, yaw " << worst.yaw_deg
            << " deg per (1 + spin in deg), pitch " << worst.pitch_deg << " deg, stopping distance "
            << gap_dist << " of it, stops " << worst_rows << " periods apart\n";
}

TEST(AnalyticCarStep, AdaptiveRk4AgreesWithTheFineReferenceAtEveryRowOnRandomlyDrawnStops) {
  // RK4: largest gaps over 200 draws in docs/design.md §9, "Step control in the analytic car".
  ExpectAgreementWithTheFineReference("adaptive", {0.02, 0.02, 0.15, 0.05, 0.003, 3e-4, 1});
}

TEST(AnalyticCarStep, ExponentialAgreesWithTheFineReferenceAtEveryRowOnRandomlyDrawnStops) {
  // Second order under the ABS's 1 kHz feedback: the same docs section states its gaps.
  ExpectAgreementWithTheFineReference("exponential", {0.02, 0.1, 0.15, 0.05, 0.05, 3e-4, 1});
}

// A stiff wheel at walking pace (a split-μ stop on snow, steered, that creeps for seconds below
// 1 m/s): a scheme whose step overshoots free rolling puts energy into the car every step (a
// W-method's stability function is negative there); the exponential step's factor e^{ha} > 0
// cannot. The planar kinetic energy, car and wheels, never rises above its lowest value so far
// by more than the robustness suite's 1e-6 of the start.
TEST(AnalyticCarStep, ExponentialStepPutsNoEnergyIntoACreepingCar) {
  const Scene scene = LoadScene(BRAKELAB_SOURCE_DIR "/scenes/car_dry_100kmh.toml",
                                {"sim.plant=\"analytic\"",
                                 "sim.analytic_car_step=\"exponential\"",
                                 "sim.output_period_s=1e-3",
                                 "sim.max_time_s=8",
                                 "vehicle.initial_speed_mps=13.17",
                                 "road.surface=\"snow\"",
                                 "road.left_surface=\"snow\"",
                                 "road.right_surface=\"cobblestone_wet\"",
                                 "tire.theta=0.894",
                                 "steering.type=\"constant\"",
                                 "steering.angle_deg=3.37",
                                 "vehicle.load_transfer=\"quasi_static\"",
                                 "vehicle.mass_kg=1464.75",
                                 "vehicle.wheelbase_m=3.123",
                                 "vehicle.cg_to_front_axle_m=1.730",
                                 "vehicle.cg_height_m=0.575",
                                 "vehicle.track_width_m=1.322",
                                 "vehicle.yaw_inertia_kgm2=4270.4",
                                 "vehicle.wheel_inertia_kgm2=1.595",
                                 "vehicle.wheel_radius_m=0.3325"});
  const RunResult r = testing::RunCarScene(scene);
  const TraceTable& tr = r.trace;
  const size_t v = tr.Column("v_mps");
  const testing::PlanarKineticEnergy energy(tr, scene.car);
  const double e0 = energy(0);
  double e_min = e0, rise = 0.0;
  const size_t rows = r.summary.stopped ? tr.rows() - 1 : tr.rows();
  for (size_t k = 0; k < rows; ++k) {
    rise = std::max(rise, energy(k) - e_min);
    e_min = std::min(e_min, energy(k));
  }
  EXPECT_LT(tr.at(rows - 1, v), 1.5);  // it did creep: the case this is about
  EXPECT_LE(rise, 1e-6 * e0);
}

}  // namespace
}  // namespace brakelab
