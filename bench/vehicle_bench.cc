// The 4-wheel Bullet car against bare Bullet vehicles, per world step, in one bench run:
// brakelab's BulletCar (plugin/bullet_car.h), the same five bodies and four hinges without any
// brakelab code (MakeBareBulletCarStepper), and Bullet's own btRaycastVehicle of the same mass,
// geometry and suspension (MakeRaycastCarStepper); bench/README.md, "The car against bare
// Bullet vehicles".
// Run: build/brakelab_bench --benchmark_filter=CarAgainstBareBullet --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <btBulletDynamicsCommon.h>
#include <time.h>

#include <array>
#include <cmath>
#include <functional>
#include <memory>

#include "brakelab/bench/bare_bullet.h"
#include "brakelab/plugin/bullet_car.h"
#include "brakelab/tire/burckhardt_tire.h"

namespace brakelab {
namespace {

constexpr int kSolverIterations = 6;  // the car's setting (plugin/README.md)
constexpr double kSimulatedS = 2.0;   // per measurement: the car is still braking at the end

// The BulletCar at CarDef's defaults on dry asphalt, 400 N·m on every brake; Bullet at `step_s`,
// the wheels in 10 substeps at 1e-3 s (the car's scheme) and in 1 at 1e-4 s.
struct BrakelabCar : bench::GroundWorld {
  double h;
  std::unique_ptr<BulletCar> car;
  explicit BrakelabCar(double step_s)
      : GroundWorld(CarDef{}.gravity_mps2, kSolverIterations), h(step_s) {
    BulletCarOptions o;
    o.wheel_substeps = step_s >= 1e-3 ? 10 : 1;
    BurckhardtDef d;
    d.c = *BurckhardtPreset("dry_asphalt");
    car = BulletCar::Attach(world, CarDef{}, Road::Uniform(std::make_shared<BurckhardtTire>(d)), o);
    for (int i = 0; i < kCarWheels; ++i) car->SetBrakeTorque(i, 400.0);
  }
};

enum Vehicle { kBrakelabCar, kBareHingeCar, kRaycastVehicle, kVehicles };

std::function<void()> MakeStepper(int vehicle, double step_s) {
  if (vehicle == kBareHingeCar) return bench::MakeBareBulletCarStepper(step_s, kSolverIterations);
  if (vehicle == kRaycastVehicle) return bench::MakeRaycastCarStepper(step_s, kSolverIterations);
  auto car = std::make_shared<BrakelabCar>(step_s);
  return [car] { car->world.stepSimulation(car->h, 1, car->h); };
}

double ThreadCpuS() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Each iteration steps every vehicle through kSimulatedS in turn (world built outside the
// timing), so the three share whatever load the machine has at that moment: the ratios are
// paired. Argument: world step in µs. Counters: CPU µs per world step of each (thread CPU time)
// and brakelab's car over each baseline.
void BM_CarAgainstBareBullet(benchmark::State& state) {
  const double h = static_cast<double>(state.range(0)) * 1e-6;
  const int steps = static_cast<int>(std::lround(kSimulatedS / h));
  std::array<double, kVehicles> cpu_s{};
  for (auto _ : state) {
    for (int v = 0; v < kVehicles; ++v) {
      state.PauseTiming();
      std::function<void()> step = MakeStepper(v, h);
      state.ResumeTiming();
      const double t0 = ThreadCpuS();
      for (int i = 0; i < steps; ++i) step();
      cpu_s[v] += ThreadCpuS() - t0;
      benchmark::ClobberMemory();
    }
  }
  const double n = static_cast<double>(state.iterations()) * steps;
  state.counters["car_us"] = cpu_s[kBrakelabCar] / n * 1e6;
  state.counters["hinge_us"] = cpu_s[kBareHingeCar] / n * 1e6;
  state.counters["raycast_us"] = cpu_s[kRaycastVehicle] / n * 1e6;
  state.counters["car_over_hinge"] = cpu_s[kBrakelabCar] / cpu_s[kBareHingeCar];
  state.counters["car_over_raycast"] = cpu_s[kBrakelabCar] / cpu_s[kRaycastVehicle];
}
BENCHMARK(BM_CarAgainstBareBullet)->Arg(1000)->Arg(100)->Unit(benchmark::kMillisecond);

// One vehicle alone, for callgrind (--benchmark_filter='CarVehicleStep/1000/2$'): arguments
// world step in µs and the vehicle (0 brakelab's BulletCar, 1 the bare hinge car, 2
// btRaycastVehicle); us_per_step per world step.
void BM_CarVehicleStep(benchmark::State& state) {
  const double h = static_cast<double>(state.range(0)) * 1e-6;
  const int steps = static_cast<int>(std::lround(kSimulatedS / h));
  for (auto _ : state) {
    state.PauseTiming();
    std::function<void()> step = MakeStepper(static_cast<int>(state.range(1)), h);
    state.ResumeTiming();
    for (int i = 0; i < steps; ++i) step();
    benchmark::ClobberMemory();
  }
  state.counters["us_per_step"] =
      benchmark::Counter(static_cast<double>(state.iterations() * steps) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CarVehicleStep)
    ->ArgsProduct({{1000, 100}, {kBrakelabCar, kBareHingeCar, kRaycastVehicle}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace brakelab
