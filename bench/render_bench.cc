// Render + encode throughput at 1280x720, 60 fps (the target: ≥ 60 frames per wall second
// for a car scene; the quarter car's figure beside it). Wall time (UseRealTime): llvmpipe and x264
// work on their own threads; the CPU time Google Benchmark reports is this thread's only, so
// measure the whole process's with `perf stat -e task-clock` or /usr/bin/time (bench/README.md).
// BM_CarSplitTopVideo720p renders the README's showcase video whole, frame by frame as `brakelab
// render` does, once per repetition. Run: build/brakelab_render_bench --benchmark_repetitions=3
// --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <filesystem>

#include "brakelab/app/parallel_runs.h"
#include "brakelab/app/render_command.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/render/renderer.h"
#include "brakelab/render/video_writer.h"
#include "brakelab/sim/car_run.h"
#include "brakelab/sim/run.h"

namespace brakelab {
namespace {

// `brakelab render`'s defaults: 1280x720 at 60 fps, the last state held 1 s.
const RenderOptions kDefaults;
const int kW = kDefaults.width, kH = kDefaults.height, kFps = kDefaults.fps;

const RunResult& PaperRun() {
  static const RunResult r = [] {
    const Scene s =
        LoadScene(BRAKELAB_SOURCE_DIR "/scenes/paper_dry_asphalt.toml", {"sim.plant=\"analytic\""});
    auto plant = BuildPlant(s);
    auto loop = BuildControlLoop(s);
    return RunBraking(*plant, *loop, BuildRoad(s), s.run);
  }();
  return r;
}

// The showcase's two runs: scenes/car_split_mu.toml with ndo and with lock, on the Bullet plant.
struct CarRuns {
  Scene scene;
  RunResult ndo, lock;
};
const CarRuns& SplitMuRuns() {
  static const CarRuns r = [] {
    CarRuns c;
    c.scene = LoadScene(BRAKELAB_SOURCE_DIR "/scenes/car_split_mu.toml");
    c.ndo = RunScene(WithController(c.scene, "ndo"));
    c.lock = RunScene(WithController(c.scene, "lock"));
    return c;
  }();
  return r;
}

RenderDef ShowcaseDef(CameraMode camera) {
  const CarRuns& c = SplitMuRuns();
  RenderDef def;
  def.camera = camera;
  def.title = "car_split_mu.toml";
  for (const SurfaceSpec& s : c.scene.road) def.road.push_back({s.start_m, SurfaceLabel(s)});
  for (const PatchSpec& p : c.scene.patches) {
    def.patches.push_back({p.bounds.x_min_m, p.bounds.x_max_m, p.bounds.y_min_m, p.bounds.y_max_m,
                           SurfaceLabel(p.surface)});
  }
  return def;
}

RenderLane CarLane(const std::string& label, const RunResult& r) {
  RenderLane l;
  l.label = label;
  l.trace = &r.trace;
  l.car = SplitMuRuns().scene.car;
  return l;
}

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Frame k at t = (k mod period) / fps, sequentially, as `brakelab render` draws them.
void Frames(benchmark::State& state, Renderer& renderer, bool encode, long period_frames) {
  const auto path = std::filesystem::temp_directory_path() / "brakelab_render_bench.mp4";
  auto video = encode ? std::make_unique<VideoWriter>(path, kW, kH, kFps) : nullptr;
  long frame = 0;
  const double cpu0 = ProcessCpuSeconds();
  for (auto _ : state) {
    const double t = static_cast<double>(frame % period_frames) / kFps;
    const auto& img = renderer.Render(t);
    if (video) video->AddFrame(img.data());
    ++frame;
  }
  const double cpu = ProcessCpuSeconds() - cpu0;
  if (video) video->Close();
  std::filesystem::remove(path);
  // CPU of every thread (llvmpipe's, x264's) per frame: comparable under load, unlike wall time.
  state.counters["cpu_ms_per_frame"] = 1e3 * cpu / static_cast<double>(std::max(frame, 1L));
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(frame), benchmark::Counter::kIsRate);
}

void QuarterCar(benchmark::State& state, bool encode) {
  auto ctx = CreateGlContext(GlBackend::kAuto, kW, kH);
  RenderDef def;
  def.road = {{0.0, "dry_asphalt"}};
  def.title = "paper_dry_asphalt.toml";
  RenderLane lane;
  lane.label = "absmc_ndo";
  lane.trace = &PaperRun().trace;
  Renderer renderer(*ctx, def, {lane});
  Frames(state, renderer, encode, 3 * kFps);
}

// One car, chase camera, forces and HUD on: the first 3.5 s of the ABS stop, looped.
void Car(benchmark::State& state, bool encode, bool hud = true) {
  auto ctx = CreateGlContext(GlBackend::kAuto, kW, kH);
  RenderDef def = ShowcaseDef(CameraMode::kChase);
  def.hud = hud;
  Renderer renderer(*ctx, def, {CarLane("ndo", SplitMuRuns().ndo)});
  Frames(state, renderer, encode, 7 * kFps / 2);
}

// The showcase: ndo and lock in split screen from the top, the first 6 s, looped.
void CarSplitTop(benchmark::State& state, bool hud) {
  auto ctx = CreateGlContext(GlBackend::kAuto, kW, kH);
  RenderDef def = ShowcaseDef(CameraMode::kTop);
  def.hud = hud;
  Renderer renderer(*ctx, def,
                    {CarLane("ndo", SplitMuRuns().ndo), CarLane("lock", SplitMuRuns().lock)});
  Frames(state, renderer, false, 6 * kFps);
}

// The showcase's whole video, `brakelab render scenes/car_split_mu.toml --controllers ndo,lock
// --camera top`: its frame count, and one pass over it per repetition (Iterations = frames).
long ShowcaseFrames() {
  const CarRuns& c = SplitMuRuns();
  const double end = std::max(c.ndo.trace.at(c.ndo.trace.rows() - 1, c.ndo.trace.Column("t_s")),
                              c.lock.trace.at(c.lock.trace.rows() - 1, c.lock.trace.Column("t_s")));
  return static_cast<long>(std::ceil((end + kDefaults.hold_s) * kFps));
}
void BM_CarSplitTopVideo720p(benchmark::State& state) {
  auto ctx = CreateGlContext(GlBackend::kAuto, kW, kH);
  Renderer renderer(*ctx, ShowcaseDef(CameraMode::kTop),
                    {CarLane("ndo", SplitMuRuns().ndo), CarLane("lock", SplitMuRuns().lock)});
  Frames(state, renderer, true, ShowcaseFrames());
}

void BM_Render720p(benchmark::State& s) { QuarterCar(s, false); }
void BM_RenderAndEncode720p(benchmark::State& s) { QuarterCar(s, true); }
void BM_CarRender720p(benchmark::State& s) { Car(s, false); }
void BM_CarRenderAndEncode720p(benchmark::State& s) { Car(s, true); }
void BM_CarRenderNoHud720p(benchmark::State& s) { Car(s, false, false); }
void BM_CarSplitTopRender720p(benchmark::State& s) { CarSplitTop(s, true); }
void BM_CarSplitTopRenderNoHud720p(benchmark::State& s) { CarSplitTop(s, false); }
BENCHMARK(BM_Render720p)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_RenderAndEncode720p)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_CarRender720p)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_CarRenderAndEncode720p)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_CarRenderNoHud720p)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_CarSplitTopRender720p)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_CarSplitTopRenderNoHud720p)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime();

}  // namespace
}  // namespace brakelab

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  // Registered here: its iteration count is the video's frame count, known once the runs exist.
  benchmark::RegisterBenchmark("BM_CarSplitTopVideo720p", brakelab::BM_CarSplitTopVideo720p)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(brakelab::ShowcaseFrames())
      ->UseRealTime();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
