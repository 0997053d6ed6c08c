// Render + encode throughput at 1280x720 for the paper scene (issue #4 target: ≥ 60 fps). Wall
// time (UseRealTime): llvmpipe and x264 work on their own threads.
// Run: build/brakelab_render_bench --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>

#include "brakelab/plugin/core/run.h"
#include "brakelab/render/renderer.h"
#include "brakelab/render/video_writer.h"
#include "brakelab/scenes/scene_loader.h"

namespace brakelab {
namespace {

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

void Frames(benchmark::State& state, bool encode) {
  constexpr int kW = 1280, kH = 720, kFps = 60;
  auto ctx = CreateGlContext(GlBackend::kAuto, kW, kH);
  RenderDef def;
  def.road = {{0.0, "dry_asphalt"}};
  def.title = "paper_dry_asphalt.toml";
  Renderer renderer(*ctx, def, {{"absmc_ndo", &PaperRun().trace, 0.33}});
  const auto path = std::filesystem::temp_directory_path() / "brakelab_render_bench.mp4";
  auto video = encode ? std::make_unique<VideoWriter>(path, kW, kH, kFps) : nullptr;
  long frame = 0;
  for (auto _ : state) {
    const auto& img = renderer.Render(static_cast<double>(frame % 180) / kFps);
    if (video) video->AddFrame(img.data());
    ++frame;
  }
  if (video) video->Close();
  std::filesystem::remove(path);
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(frame), benchmark::Counter::kIsRate);
}

void BM_Render720p(benchmark::State& s) { Frames(s, false); }
void BM_RenderAndEncode720p(benchmark::State& s) { Frames(s, true); }
BENCHMARK(BM_Render720p)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_RenderAndEncode720p)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();

}  // namespace
}  // namespace brakelab

BENCHMARK_MAIN();
