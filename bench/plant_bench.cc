// Cost per physics step of each plant, and the constant-torque scene end to end (issue #2 targets:
// Bullet quarter-car step ≤ 1.25× the bare-Bullet step; that scene ≥ 50× real time).
// Run: build/brakelab_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <memory>

#include "bench/bare_bullet.h"
#include "plugin/bullet_plant.h"
#include "plugin/core/analytic_plant.h"
#include "plugin/core/run.h"
#include "plugin/tire/burckhardt_tire.h"
#include "scenes/scene_loader.h"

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

}  // namespace
}  // namespace brakelab

BENCHMARK_MAIN();
