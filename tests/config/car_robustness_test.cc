// Randomised robustness of the car across its documented envelope (scenes/README.md, "The car's
// envelope"): vehicles drawn over every car key (mass, CG position and height, track, wheelbase,
// inertias, suspension, wheel mass/J/R), speeds, surfaces and θ, split-μ roads, steering and
// controllers, on both plants. A draw outside a key's rule must be refused at that key; every
// other run must be finite and physically possible:
//   - every wheel's |F| ≤ μmax Fz (μmax of the best surface on the road, θ included);
//   - ΣFz = m g on average over the run (the quasi-static transfer: at every row on its wheels);
//   - the planar kinetic energy ½ m v² + ½ I_z r² + Σ ½ J ω² never rises (no drive), and the speed
//     never rises past what the lowest energy so far allows (a spinning car may trade yaw for v);
//   - a stop is no shorter than v0²/(2 g min(μmax, a/h)): past a/h the rear lifts;
//   - lift-off and overturning are reported exactly when the trace shows them: the summary's
//     air time per wheel is the trace's spells of Fz = 0 of at least kAirMinDuration_s, and
//     end_reason is overturned exactly when the last row is past the static tipping angle
//     (car_run.h) or, under the quasi-static transfer, two wheels are at Fz = 0.
// Seeded: the same vehicles every time. BRAKELAB_CAR_ROBUSTNESS_CASES=N runs N cases per shard
// instead of the CI size (scenes/README.md says how to run it large).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "brakelab/config/scene_loader.h"
#include "brakelab/sim/car_run.h"
#include "brakelab/tests/support/scene_run.h"
#include "brakelab/tire/burckhardt_tire.h"

namespace brakelab {
namespace {

struct CarDraw {
  std::vector<std::string> overrides;
  std::string bad_key;  // the key drawn outside its rule, if any
  std::string description;
};

CarDraw DrawCar(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  CarDraw d;
  auto set = [&](const std::string& key, double value) {
    std::ostringstream os;
    os.precision(17);
    os << key << "=" << value;
    d.overrides.push_back(os.str());
  };
  // scenes/README.md, "The car's envelope": a passenger car to a light van. The inertias, spring
  // and damper scale with the drawn car so that the body's modes stay those of a car.
  const double mass = in(800.0, 2500.0), wheelbase = in(2.2, 3.2), track = in(1.3, 1.7);
  const double scale = mass / 1093.3;
  set("vehicle.mass_kg", mass);
  set("vehicle.wheelbase_m", wheelbase);
  set("vehicle.cg_to_front_axle_m", wheelbase * in(0.35, 0.65));
  set("vehicle.cg_height_m", in(0.4, 1.0));
  set("vehicle.track_width_m", track);
  set("vehicle.yaw_inertia_kgm2", 1791.6 * scale * std::pow(wheelbase / 2.578, 2) * in(0.7, 1.3));
  set("vehicle.pitch_inertia_kgm2", 1565.8 * scale * std::pow(wheelbase / 2.578, 2) * in(0.7, 1.3));
  set("vehicle.roll_inertia_kgm2", 207.3 * scale * std::pow(track / 1.387, 2) * in(0.7, 1.3));
  const double k = 22000.0 * scale * in(0.7, 1.5);
  set("vehicle.suspension_stiffness_npm", k);
  set("vehicle.suspension_damping_nspm", 2.0 * in(0.2, 0.5) * std::sqrt(k * mass / 4.0));
  set("vehicle.wheel_mass_kg", in(12.0, 35.0));
  set("vehicle.wheel_inertia_kgm2", in(0.8, 3.0));
  set("vehicle.wheel_radius_m", in(0.28, 0.38));
  set("vehicle.initial_speed_mps", in(10.0, 40.0));
  const auto& surfaces = BurckhardtPresetNames();
  auto pick = [&](const auto& v) { return v[static_cast<size_t>(u(rng) * v.size()) % v.size()]; };
  const std::string surface = pick(surfaces);
  d.overrides.push_back("road.surface=\"" + surface + "\"");
  set("tire.theta", in(0.5, 1.0));
  std::string road = surface;
  if (u(rng) < 0.25) {  // split-μ
    const std::string right = pick(surfaces);
    d.overrides.push_back("road.left_surface=\"" + surface + "\"");
    d.overrides.push_back("road.right_surface=\"" + right + "\"");
    road += "|" + right;
  }
  if (u(rng) < 0.3) {  // a constant steer: braking in a turn, or a turn that rolls the car over
    d.overrides.push_back("steering.type=\"constant\"");
    set("steering.angle_deg", in(-4.0, 4.0));
  }
  if (u(rng) < 0.25) d.overrides.push_back("controller.type=\"lock\"");
  if (u(rng) < 0.3) d.overrides.push_back("vehicle.load_transfer=\"quasi_static\"");
  set("sim.max_time_s", 8.0);
  // One draw in ten breaks one key's rule; it must be refused at that key.
  const double bad = u(rng);
  if (bad < 0.03) {
    set("vehicle.cg_height_m", in(0.1, 0.28));  // at or below the hubs
    d.bad_key = "vehicle.cg_height_m";
  } else if (bad < 0.06) {
    set("vehicle.track_width_m", -in(0.0, 1.0));
    d.bad_key = "vehicle.track_width_m";
  } else if (bad < 0.1) {
    set("vehicle.suspension_stiffness_npm", -in(1.0, 1e4));
    d.bad_key = "vehicle.suspension_stiffness_npm";
  }
  std::ostringstream os;
  for (const std::string& o : d.overrides) os << o << " ";
  os << "(" << road << ")";
  d.description = os.str();
  return d;
}

struct Outcome {
  int ran = 0, overturned = 0, lifted = 0;
};

void CheckCarRun(const Scene& s, Outcome& outcome) {
  const Road road = BuildRoad(s);
  RunResult r;
  try {
    r = testing::RunCarScene(s);
  } catch (const std::exception& e) {
    FAIL() << "a loaded car scene failed to run: " << e.what();
  }
  ++outcome.ran;
  const bool bullet = s.plant == PlantKind::kBullet;
  const bool quasi_static = !bullet && s.car.load_transfer == LoadTransfer::kQuasiStatic;
  const RunSummary& sum = r.summary;
  const TraceTable& tr = r.trace;
  const CarMassProperties p = DeriveMassProperties(s.car);
  const double g = s.car.gravity_mps2, weight = s.car.mass_kg * g;
  const double v0 = s.car.initial_speed_mps, h = s.physics_step_s;
  double mu_max = 0.0;
  for (const RoadSegment& seg : road.segments()) mu_max = std::max(mu_max, seg.tire->MuMax());
  for (const RoadPatch& patch : road.patches()) mu_max = std::max(mu_max, patch.tire->MuMax());

  const size_t rows = tr.rows();
  ASSERT_GT(rows, 2u);
  const size_t t_col = tr.Column("t_s"), v_col = tr.Column("v_mps");
  const size_t pitch_col = tr.Column("pitch_deg"), roll_col = tr.Column("roll_deg");
  std::array<size_t, kCarWheels> fx, fy, fz;
  for (int i = 0; i < kCarWheels; ++i) {
    const std::string w(kCarWheelNames[i]);
    fx[i] = tr.Column(w + "_fx_n");
    fy[i] = tr.Column(w + "_fy_n");
    fz[i] = tr.Column(w + "_fz_n");
  }
  // Every physical column finite (a controller's own signals are NaN where it has none).
  for (size_t c = 0; c < tr.columns.size(); ++c) {
    const std::string& name = tr.columns[c];
    if (name.ends_with("slip_rate_est") || name.ends_with("theta_hat") || name.ends_with("d_hat")) {
      continue;
    }
    for (size_t k = 0; k < rows; ++k) ASSERT_TRUE(std::isfinite(tr.at(k, c))) << name;
  }
  const testing::PlanarKineticEnergy energy(tr, s.car);
  const double deg = std::numbers::pi / 180.0;
  // With body dynamics the pitch, roll and heave and the springs hold energy the planar sum
  // leaves out, and Bullet's speed includes the CG's vertical motion: bounds to 1 % of the start.
  const double e0 = energy(0), v_tol = quasi_static ? 1e-6 * v0 : 0.01 * v0;
  const double e_tol = quasi_static ? 1e-6 * e0 : 0.01 * e0;
  // The stop row is interpolated between two steps; the overturn row is the support's edge.
  const size_t on_wheels = sum.stopped || sum.end_reason == "overturned" ? rows - 1 : rows;
  // Against the lowest value so far: no rise, however slow, builds up.
  double fz_total = 0.0, e_min = e0;
  for (size_t k = 0; k < rows; ++k) {
    SCOPED_TRACE("t = " + std::to_string(tr.at(k, t_col)));
    double sum_fz = 0.0;
    for (int i = 0; i < kCarWheels; ++i) {
      const double z = tr.at(k, fz[i]);
      ASSERT_GE(z, 0.0);
      ASSERT_LE(std::hypot(tr.at(k, fx[i]), tr.at(k, fy[i])), mu_max * z * (1.0 + 1e-9) + 1e-6);
      sum_fz += z;
    }
    if (k < on_wheels) {
      if (quasi_static) {
        ASSERT_NEAR(sum_fz, weight, 1e-9 * weight);
      }
      // A spinning car may turn yaw energy into speed, never more than its energy holds.
      ASSERT_LE(tr.at(k, v_col), std::sqrt(2.0 * e_min / s.car.mass_kg) + v_tol);
      ASSERT_LE(energy(k), e_min + e_tol);
      fz_total += sum_fz;
    }
    e_min = std::min(e_min, energy(k));
  }
  // ΣFz averages m g (less m Δv_z / T) unless the body went over: rising onto two wheels and
  // falling then move its CG a body's height.
  if (sum.end_reason != "overturned") {
    EXPECT_NEAR(fz_total / static_cast<double>(on_wheels), weight,
                (quasi_static ? 1e-9 : 0.03) * weight);
  }

  // Lift-off as the trace shows it: rows every physics step here (sim.output_period_s = step).
  for (int i = 0; i < kCarWheels; ++i) {
    double air = 0.0, spell = 0.0;
    for (size_t k = 1; k < on_wheels; ++k) {
      if (tr.at(k, fz[i]) == 0.0) {
        spell += h;
      } else {
        if (spell >= kAirMinDuration_s) air += spell;
        spell = 0.0;
      }
    }
    if (spell >= kAirMinDuration_s) air += spell;
    // The last step is counted by the run but its row is interpolated (a stop) or the overturn's.
    EXPECT_NEAR(sum.wheels[i].air_time_s, air, h + kAirMinDuration_s + 1e-9) << kCarWheelNames[i];
    if (sum.wheels[i].air_time_s > 0.0) ++outcome.lifted;
  }
  // Overturning as the trace shows it.
  const size_t last = rows - 1;
  int zero_loads = 0;
  for (int i = 0; i < kCarWheels; ++i) zero_loads += tr.at(last, fz[i]) == 0.0;
  // Past the tipping angle (docs/design.md §9), or (quasi-static) two wheels at Fz = 0.
  CarState end;
  end.pitch_rad = tr.at(last, pitch_col) * deg;
  end.roll_rad = tr.at(last, roll_col) * deg;
  const bool past = PastTippingAngle(s.car, end) || (quasi_static && zero_loads >= 2);
  EXPECT_EQ(sum.end_reason == "overturned", past);
  if (past) ++outcome.overturned;
  EXPECT_EQ(sum.stopped, sum.end_reason == "stopped");
  if (sum.stopped) {
    // The lift limit: no stop on the wheels decelerates past g a/h.
    const double vs = s.run.stop_speed_mps;
    const double decel = g * std::min(mu_max, p.a_m / s.car.cg_height_m);
    EXPECT_GE(sum.stopping_distance_m,
              (v0 * v0 - vs * vs) / (2.0 * decel) * (1.0 - (quasi_static ? 1e-3 : 0.03)));
  }
}

int CasesPerShard(int ci_cases) {
  if (const char* n = std::getenv("BRAKELAB_CAR_ROBUSTNESS_CASES")) return std::atoi(n);
#if defined(__SANITIZE_ADDRESS__)
  return std::max(1, ci_cases / 4);
#else
  return ci_cases;
#endif
}

// Draws until `cases` scenes ran (a refused draw is checked and does not count), at most three
// times as many draws.
Outcome CheckShard(std::mt19937_64& rng, PlantKind plant, int cases) {
  Outcome outcome;
  const int wanted = CasesPerShard(cases);
  for (int c = 0; outcome.ran < wanted && c < 3 * wanted; ++c) {
    CarDraw d = DrawCar(rng);
    d.overrides.push_back(std::string("sim.plant=\"") +
                          (plant == PlantKind::kBullet ? "bullet" : "analytic") + "\"");
    d.overrides.push_back("sim.output_period_s=1e-3");  // = sim.physics_step_s: every step
    SCOPED_TRACE(d.description);
    Scene s;
    try {
      s = LoadScene(BRAKELAB_SOURCE_DIR "/scenes/car_dry_100kmh.toml", d.overrides);
    } catch (const SceneError& e) {
      EXPECT_EQ(e.key(), d.bad_key) << e.what();
      EXPECT_GE(e.line(), 1) << e.what();
      continue;
    }
    EXPECT_TRUE(d.bad_key.empty()) << "accepted " << d.bad_key << " outside its rule";
    CheckCarRun(s, outcome);
  }
  return outcome;
}

class CarRobustness : public ::testing::TestWithParam<int> {};

TEST_P(CarRobustness, AnalyticCarRunsAreRefusedOrPhysicallyPossible) {
  std::mt19937_64 rng(5000 + GetParam());
  const Outcome o = CheckShard(rng, PlantKind::kAnalytic, 12);
  EXPECT_GT(o.ran, 0);
}

TEST_P(CarRobustness, BulletCarRunsAreRefusedOrPhysicallyPossible) {
  std::mt19937_64 rng(6000 + GetParam());
  const Outcome o = CheckShard(rng, PlantKind::kBullet, 4);
  EXPECT_GT(o.ran, 0);
}

INSTANTIATE_TEST_SUITE_P(Shard, CarRobustness, ::testing::Range(0, 8));  // 8 × 12 and 8 × 4

}  // namespace
}  // namespace brakelab
