// Cost per physics step of each plant, and the constant-torque scene end to end (the targets:
// Bullet quarter-car step ≤ 1.25× the bare-Bullet step; that scene ≥ 50× real time). The 4-wheel
// Bullet car per world step against bare Bullet with its bodies and joints, in both step schemes,
// and an ABS stop of the car from 100 km/h (the car_dry_100kmh target: ≥ 40× real time).
// Run: build/brakelab_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <btBulletDynamicsCommon.h>

#include <array>
#include <cmath>
#include <functional>
#include <memory>

#include "brakelab/bench/bare_bullet.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/controller/absmc.h"
#include "brakelab/plugin/bullet_car.h"
#include "brakelab/plugin/bullet_plant.h"
#include "brakelab/sim/car_run.h"
#include "brakelab/sim/run.h"
#include "brakelab/tire/burckhardt_tire.h"
#include "brakelab/vehicle/analytic_plant.h"

namespace brakelab {
namespace {

constexpr double kStep = 1e-4;
constexpr int kStepsPerIteration = 20000;  // 2 s of braking at 1000 N·m: the car is still moving

Road DryAsphalt() {
  BurckhardtDef d;
  d.c = *BurckhardtPreset("dry_asphalt");
  return Road::Uniform(std::make_shared<BurckhardtTire>(d));
}

template <typename MakePlant, typename StepFn>
void StepLoop(benchmark::State& state, MakePlant make, StepFn step) {
  for (auto _ : state) {
    state.PauseTiming();
    auto plant = make();
    state.ResumeTiming();
    for (int i = 0; i < kStepsPerIteration; ++i) step(*plant);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kStepsPerIteration);
  state.counters["us_per_step"] =
      benchmark::Counter(static_cast<double>(state.iterations() * kStepsPerIteration) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_AnalyticPlantStep(benchmark::State& state) {
  StepLoop(
      state, [] { return std::make_unique<AnalyticPlant>(QuarterCarDef{}, DryAsphalt(), kStep); },
      [](Plant& p) { p.Advance(1000.0); });
}
BENCHMARK(BM_AnalyticPlantStep)->Unit(benchmark::kMillisecond);

// Argument: sequential-impulse iterations per substep (4: brakelab's default; 10: Bullet's).
void BM_BulletQuarterCarStep(benchmark::State& state) {
  BulletWorldDef w;
  w.solver_iterations = static_cast<int>(state.range(0));
  StepLoop(
      state, [&] { return std::make_unique<BulletPlant>(QuarterCarDef{}, DryAsphalt(), w); },
      [](Plant& p) { p.Advance(1000.0); });
}
BENCHMARK(BM_BulletQuarterCarStep)->Arg(4)->Arg(10)->Unit(benchmark::kMillisecond);

void BM_BareBulletStep(benchmark::State& state) {
  const int iterations = static_cast<int>(state.range(0));
  StepLoop(
      state, [&] { return std::make_unique<bench::BareBulletWorld>(kStep, iterations); },
      [](bench::BareBulletWorld& w) { w.Step(); });
}
BENCHMARK(BM_BareBulletStep)->Arg(4)->Arg(10)->Unit(benchmark::kMillisecond);

// The quarter car's two step schemes over the same 2 s of braking at 1000 N·m, against bare Bullet
// at the same world step (4 solver iterations). Args: {Bullet step [µs], wheel substeps}; 100/1 is
// everything at 1e-4 s, 1000/10 Bullet at 1e-3 s with the wheel loop in 10 substeps
// (plugin/README.md, "Wheel substeps"). us_per_step is per Bullet step.
constexpr double kSchemeSimulatedS = 2.0;

template <typename Make, typename StepFn>
void SchemeLoop(benchmark::State& state, double step_s, Make make, StepFn step) {
  const long steps = std::lround(kSchemeSimulatedS / step_s);
  for (auto _ : state) {
    state.PauseTiming();
    auto p = make();
    state.ResumeTiming();
    for (long i = 0; i < steps; ++i) step(*p);
    benchmark::ClobberMemory();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["us_per_step"] = benchmark::Counter(
      n * steps * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["realtime_factor"] =
      benchmark::Counter(n * kSchemeSimulatedS, benchmark::Counter::kIsRate);
}

void BM_BulletQuarterCarScheme(benchmark::State& state) {
  BulletWorldDef w;
  w.physics_step_s = static_cast<double>(state.range(0)) * 1e-6;
  w.wheel_substeps = static_cast<int>(state.range(1));
  SchemeLoop(
      state, w.physics_step_s,
      [&] { return std::make_unique<BulletPlant>(QuarterCarDef{}, DryAsphalt(), w); },
      [](Plant& p) { p.Advance(1000.0); });
}
BENCHMARK(BM_BulletQuarterCarScheme)
    ->Args({100, 1})
    ->Args({1000, 10})
    ->Unit(benchmark::kMillisecond);

void BM_BareBulletScheme(benchmark::State& state) {
  const double step_s = static_cast<double>(state.range(0)) * 1e-6;
  SchemeLoop(
      state, step_s, [&] { return std::make_unique<bench::BareBulletWorld>(step_s, 4); },
      [](bench::BareBulletWorld& w) { w.Step(); });
}
BENCHMARK(BM_BareBulletScheme)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

// The constant-torque scene (scenes/paper_dry_asphalt_constant.toml) from file to summary.
void DefaultScene(benchmark::State& state, const char* plant) {
  double simulated_s = 0.0;
  for (auto _ : state) {
    Scene scene = LoadScene(BRAKELAB_SOURCE_DIR "/scenes/paper_dry_asphalt_constant.toml",
                            {std::string("sim.plant=\"") + plant + "\""});
    auto p = BuildPlant(scene);
    auto loop = BuildControlLoop(scene);
    const RunResult r = RunBraking(*p, *loop, BuildRoad(scene), scene.run);
    simulated_s += r.summary.stopping_time_s;
    benchmark::DoNotOptimize(r.summary.stopping_distance_m);
  }
  state.counters["realtime_factor"] =
      benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);  // simulated s per wall s
}
BENCHMARK_CAPTURE(DefaultScene, bullet, "bullet")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(DefaultScene, analytic, "analytic")->Unit(benchmark::kMillisecond);

// ---- The 4-wheel car -------------------------------------------------------------------------

}  // namespace

namespace bench {
// bare_bullet.cc: the car's bodies and joints in bare Bullet, stepped at step_s.
std::function<void()> MakeBareBulletCarStepper(double step_s, int solver_iterations);
}  // namespace bench

namespace {

// A Bullet world with the car (CarDef defaults: 100 km/h on dry asphalt), as a user builds it.
struct CarBench {
  double h;
  bench::GroundWorld ground;  // declared first: the car leaves the world before it goes
  std::unique_ptr<BulletCar> car;
  CarBench(double step_s, int substeps, int solver_iterations)
      : h(step_s), ground(CarDef{}.gravity_mps2, solver_iterations) {
    BulletCarOptions o;
    o.wheel_substeps = substeps;
    car = BulletCar::Attach(ground.world, CarDef{}, DryAsphalt(), o);
  }
  ~CarBench() { car.reset(); }
  void Step() { ground.world.stepSimulation(h, 1, h); }
};

// The world steps of 2 s of simulated time at `step_s`, per iteration.
template <typename Make, typename StepFn>
void CarStepLoop(benchmark::State& state, double step_s, Make make, StepFn step) {
  const int steps = static_cast<int>(std::lround(2.0 / step_s));
  for (auto _ : state) {
    state.PauseTiming();
    auto world = make();
    state.ResumeTiming();
    for (int i = 0; i < steps; ++i) step(*world);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * steps);
  state.counters["us_per_step"] =
      benchmark::Counter(static_cast<double>(state.iterations() * steps) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["realtime_factor"] =  // simulated s per wall s, stepping only
      benchmark::Counter(static_cast<double>(state.iterations()) * 2.0,
                         benchmark::Counter::kIsRate);
}

// Arguments: world step in µs (100: everything at 1e-4 s; 1000: Bullet at 1e-3 s with 10 wheel
// substeps), solver iterations (6: the car's setting, plugin/README.md; 4 and 10 to compare).
void BM_BulletCarStep(benchmark::State& state) {
  const double h = state.range(0) * 1e-6;
  const int substeps = state.range(0) >= 1000 ? 10 : 1, iterations = state.range(1);
  CarStepLoop(
      state, h,
      [&] {
        auto b = std::make_unique<CarBench>(h, substeps, iterations);
        for (int i = 0; i < kCarWheels; ++i) b->car->SetBrakeTorque(i, 400.0);
        return b;
      },
      [](CarBench& b) { b.Step(); });
}
BENCHMARK(BM_BulletCarStep)
    ->Args({100, 6})
    ->Args({100, 4})
    ->Args({100, 10})
    ->Args({1000, 6})
    ->Unit(benchmark::kMillisecond);

void BM_BareBulletCarStep(benchmark::State& state) {
  const double h = state.range(0) * 1e-6;
  const int iterations = state.range(1);
  CarStepLoop(
      state, h,
      [&] {
        return std::make_unique<std::function<void()>>(
            bench::MakeBareBulletCarStepper(h, iterations));
      },
      [](std::function<void()>& step) { step(); });
}
BENCHMARK(BM_BareBulletCarStep)
    ->Args({100, 6})
    ->Args({100, 4})
    ->Args({100, 10})
    ->Args({1000, 6})
    ->Unit(benchmark::kMillisecond);

// The car_dry_100kmh scene's work: the ECU-rate ABSMC (scenes/ecu_1khz.toml tuning, 1 kHz) on
// every wheel, from 100 km/h on dry asphalt until 0.5 m/s, world built and car attached inside
// the timing. Argument: world step in µs, as above (6 solver iterations).
void BM_CarDryAbs(benchmark::State& state) {
  const double h = state.range(0) * 1e-6;
  const int substeps = state.range(0) >= 1000 ? 10 : 1;
  auto nominal = std::make_shared<BurckhardtTire>(BurckhardtDef{});
  double simulated_s = 0.0, distance_m = 0.0;
  for (auto _ : state) {
    CarBench b(h, substeps, 6);
    const CarDef d = b.car->def();
    for (int i = 0; i < kCarWheels; ++i) {
      AbsmcDef a;
      a.k1 = 300.0;
      a.k2 = 200.0;
      a.rho1 = 40.0;
      const double fz = b.car->mass_properties().static_fz_n[i];
      a.model.mass_kg = fz / d.gravity_mps2;
      a.model.wheel_inertia_kgm2 = d.wheel_inertia_kgm2;
      a.model.wheel_radius_m = d.wheel_radius_m;
      a.model.normal_load_n = fz;
      a.model.mu = [nominal](double s) { return nominal->Mu(s); };
      a.model.mu_slope = [nominal](double s) { return nominal->MuSlope(s); };
      ControlLoopDef cd;
      cd.physics_step_s = h / substeps;
      cd.control_period_s = 1e-3;
      b.car->SetControlLoop(i, std::make_unique<ControlLoop>(MakeAbsmc(a), cd));
    }
    while (b.car->State().speed_mps > 0.5 && b.car->State().t_s < 10.0) b.Step();
    simulated_s += b.car->State().t_s;
    // The counter below uses it, so the run cannot be optimised away. (With
    // benchmark::DoNotOptimize(distance_m) here, GCC 12 + benchmark 1.7.1 reported 0.344, the
    // wheel radius, as the distance; the printed run said 35.7 m.)
    distance_m = b.car->State().x_m;
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
  state.counters["stop_distance_m"] = distance_m;
}
BENCHMARK(BM_CarDryAbs)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

// scenes/car_dry_100kmh.toml from file to summary on each plant, the trace dropped (DiscardTrace):
// the analytic car with its body dynamics (the default) and with the quasi-static transfer.
void CarScene(benchmark::State& state, const char* plant, const char* load_transfer,
              const char* analytic_step = "exponential") {
  double simulated_s = 0.0;
  for (auto _ : state) {
    const Scene scene = LoadScene(BRAKELAB_SOURCE_DIR "/scenes/car_dry_100kmh.toml",
                                  {std::string("sim.plant=\"") + plant + "\"",
                                   std::string("vehicle.load_transfer=\"") + load_transfer + "\"",
                                   std::string("sim.analytic_car_step=\"") + analytic_step + "\""});
    auto p = BuildCarPlant(scene);
    std::array<std::unique_ptr<ControlLoop>, kCarWheels> owned;
    std::array<ControlLoop*, kCarWheels> loops{};
    for (int i = 0; i < kCarWheels; ++i) {
      owned[i] = BuildControlLoop(scene, i);
      loops[i] = owned[i].get();
    }
    DiscardTrace sink;
    const RunResult r = RunCarBraking(*p, loops, BuildCarRunDef(scene), scene.car, BuildRoad(scene),
                                      scene.run, &sink);
    simulated_s += r.summary.stopping_time_s;
    benchmark::DoNotOptimize(r.summary.stopping_distance_m);
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(CarScene, bullet, "bullet", "dynamic")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(CarScene, analytic, "analytic", "dynamic")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(CarScene, analytic_quasi_static, "analytic", "quasi_static")
    ->Unit(benchmark::kMillisecond);
// RK4 in as many parts as the wheel spin's stiffness needs: the accurate scheme beside the default.
BENCHMARK_CAPTURE(CarScene, analytic_rk4, "analytic", "dynamic", "adaptive")
    ->Unit(benchmark::kMillisecond);
// The fine reference (RK4 at 1e-4 s every step): the baseline the other schemes are quoted against.
BENCHMARK_CAPTURE(CarScene, analytic_fixed, "analytic", "dynamic", "fixed")
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace brakelab

BENCHMARK_MAIN();
