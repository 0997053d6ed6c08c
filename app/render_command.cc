#include "brakelab/app/render_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <ostream>
#include <thread>

#include "brakelab/app/commands.h"
#include "brakelab/app/out_dir.h"
#include "brakelab/app/output.h"
#include "brakelab/app/parallel_runs.h"
#include "brakelab/app/progress.h"
#include "brakelab/app/publish.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/render/renderer.h"
#include "brakelab/render/video_writer.h"
#include "brakelab/sim/run.h"

namespace brakelab {
namespace {

// A quarter-car run's rows as its thread produces them (the pipelined trace, render/README.md
// "Pipelined"): the drawing thread takes them over as the frames need them.
class SharedTrace final : public TraceSink {
 public:
  void Columns(const std::vector<std::string>& names) override {
    const std::lock_guard lock(mutex_);
    arrived_.columns = names;
    t_column_ = arrived_.Column("t_s");
  }
  void Row(std::span<const double> values) override {
    const std::lock_guard lock(mutex_);
    arrived_.AddRow(values);
    changed_.notify_all();
  }
  // The run ended: with its result, or with its error.
  void Finish(RunResult result, std::exception_ptr error) {
    const std::lock_guard lock(mutex_);
    result_ = std::move(result);
    error_ = error;
    done_ = true;
    changed_.notify_all();
  }
  // Appends the rows that arrived to `trace` (its columns set on the first call), first waiting
  // until `trace` holds a row past t_s or the run has ended. Returns whether the run has ended
  // (its error rethrown) and whether rows were appended.
  bool Take(TraceTable& trace, double t_s, bool& grew) {
    std::unique_lock lock(mutex_);
    const auto last_t = [&](const TraceTable& t) { return t.at(t.rows() - 1, t_column_); };
    changed_.wait(lock, [&] {
      return done_ || (arrived_.rows() > 0 && last_t(arrived_) > t_s) ||
             (trace.rows() > 0 && last_t(trace) > t_s);
    });
    if (trace.columns.empty()) trace.columns = arrived_.columns;
    grew = !arrived_.values.empty();
    trace.values.insert(trace.values.end(), arrived_.values.begin(), arrived_.values.end());
    arrived_.values.clear();
    if (error_) std::rethrow_exception(error_);
    return done_;
  }
  RunResult& result() { return result_; }  // once Take returned true

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  TraceTable arrived_;
  size_t t_column_ = 0;
  RunResult result_;
  std::exception_ptr error_;
  bool done_ = false;
};

// Joins its threads on every way out of the scope.
struct Joined {
  std::vector<std::thread> threads;
  ~Joined() {
    for (std::thread& t : threads) t.join();
  }
};

namespace fs = std::filesystem;

// --gl, --camera, the frame size and rate: false (the message on `err`) for a value outside
// their rules.
bool ParseRenderOptions(const RenderOptions& opts, GlBackend& backend, CameraMode& camera,
                        std::ostream& err) {
  try {
    backend = ParseGlBackend(opts.gl);
    camera = ParseCameraMode(opts.camera);
  } catch (const std::invalid_argument& e) {
    err << "error: " << e.what() << "\n";
    return false;
  }
  if (opts.width < 16 || opts.height < 16 || opts.width % 2 || opts.height % 2 ||
      opts.width > 7680 || opts.height > 4320 || opts.fps < 1 || opts.fps > 240) {
    err << "error: --width/--height: expected even sizes in [16, 7680]x[16, 4320]; --fps in [1, "
           "240]\n";
    return false;
  }
  return true;
}

// The lanes' scenes: the scene with its --set overrides and --plant, once per --controllers name
// (each lane's folder in `folders`), or once with its own controller. False for bad input.
bool LoadRenderScenes(const RenderOptions& opts, std::vector<Scene>& scenes,
                      std::vector<std::string>& folders, std::ostream& err) {
  std::optional<PlantKind> plant;
  if (!ParsePlantFlag(opts.plant, plant, err)) return false;
  Scene base;
  try {
    base = LoadScene(opts.scene_path, opts.overrides);
  } catch (const SceneError& e) {
    err << "error: " << e.what() << "\n";
    return false;
  }
  // --plant after the scene's own sim.plant was checked (as in `run`).
  if (plant) base.plant = *plant;
  scenes = {base};
  folders.clear();  // each lane's folder under --out (one lane: --out itself)
  if (!opts.controllers.empty()) {
    auto variants = ControllerVariants(base, opts.controllers, err);
    if (!variants) return false;
    scenes = std::move(*variants);
    auto named = RunFolders(opts.controllers, err);
    if (!named) return false;
    folders = std::move(*named);
  }
  return true;
}

// Each lane's label (its folder, or its controller's name as the summary will give it), trace
// (the pipelined one while its run goes on) and vehicle.
std::vector<RenderLane> BuildLanes(const std::vector<Scene>& scenes,
                                   const std::vector<std::string>& folders,
                                   std::vector<RunResult>& results, std::vector<TraceTable>& traces,
                                   bool pipelined) {
  std::vector<RenderLane> lanes;
  for (size_t i = 0; i < scenes.size(); ++i) {
    RenderLane lane;
    // (The controller's name, as the run's summary will give it.)
    lane.label = !folders.empty() ? folders[i]
                 : pipelined      ? BuildController(scenes[i])->Name()
                                  : results[i].summary.controller;
    lane.trace = pipelined ? &traces[i] : &results[i].trace;
    lane.wheel_radius_m = scenes[i].wheel_radius_m();
    if (scenes[i].is_car()) lane.car = scenes[i].car;
    lanes.push_back(std::move(lane));
  }
  return lanes;
}

// The frame size, camera, HUD switches, title and the road's stripes and patches from the first
// lane's scene; a pipelined render's torque chart spans the brakes' range.
RenderDef BuildRenderDef(const RenderOptions& opts, CameraMode camera,
                         const std::vector<Scene>& scenes, bool pipelined) {
  const Scene& base = scenes.front();
  RenderDef def;
  def.width = opts.width;
  def.height = opts.height;
  def.camera = camera;
  def.hud = opts.hud;
  def.forces = opts.forces;
  def.markers = opts.markers;
  def.title = fs::path(base.source).filename().string();
  for (const SurfaceSpec& s : base.road) {
    def.road.push_back({s.start_m, base.tire_model == "tabulated" ? "tabulated"
                                   : s.has_coefficients           ? "custom"
                                                                  : s.preset});
  }
  for (const PatchSpec& p : base.patches) {
    def.patches.push_back({p.bounds.x_min_m, p.bounds.x_max_m, p.bounds.y_min_m, p.bounds.y_max_m,
                           base.tire_model == "tabulated" ? "tabulated" : SurfaceLabel(p.surface)});
  }
  if (pipelined) {
    // The chart's range is the brakes' (known before the runs end), not the runs' peak.
    for (const Scene& sc : scenes) {
      def.torque_range_nm = std::max(def.torque_range_nm, sc.brake.max_torque_nm);
    }
  }
  return def;
}

// Each lane's trace and summary, staged as one publication each (summary last, app/publish.h).
std::vector<std::unique_ptr<Publication>> StageLaneOutputs(
    const fs::path& dir, const std::vector<Scene>& scenes, const std::vector<std::string>& folders,
    std::vector<RunResult>& results, std::vector<TraceTable>& traces, bool pipelined) {
  std::vector<std::unique_ptr<Publication>> pubs;
  for (size_t i = 0; i < scenes.size(); ++i) {
    if (pipelined) results[i].trace = traces[i];
    const fs::path run_dir = folders.empty() ? dir : dir / folders[i];
    fs::create_directories(run_dir);
    // One unit, summary last (app/publish.h).
    pubs.push_back(std::make_unique<Publication>(run_dir, "summary.json"));
    pubs.back()->Write(TraceFileName(scenes[i].trace_format),
                       TraceFile(results[i], scenes[i].trace_format));
    for (const std::string& other : OtherTraceFileNames(scenes[i].trace_format))
      pubs.back()->Remove(other);
    pubs.back()->Write("summary.json", SummaryJson(results[i], scenes[i]));
  }
  return pubs;
}

// Each lane's stop, one line per lane.
void PrintLaneStops(std::ostream& out, const std::vector<RunResult>& results,
                    const std::vector<RenderLane>& lanes) {
  for (size_t i = 0; i < results.size(); ++i) {
    // A run that did not stop has no stopping distance, so no ratio to the ideal one either.
    const RunSummary& rs = results[i].summary;
    char line[160];
    if (rs.stopped) {
      std::snprintf(line, sizeof line, "  %s: stopped in %.3f m in %.3f s, distance ratio %.4f\n",
                    lanes[i].label.c_str(), rs.stopping_distance_m, rs.stopping_time_s,
                    rs.distance_ratio);
    } else {
      std::snprintf(line, sizeof line, "  %s: not stopped after %.3f m in %.3f s\n",
                    lanes[i].label.c_str(), rs.stopping_distance_m, rs.stopping_time_s);
    }
    out << line;
  }
}

}  // namespace

int RenderCommand(const RenderOptions& opts, std::ostream& out, std::ostream& err) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point started = Clock::now();
  GlBackend backend;
  CameraMode camera;
  if (!ParseRenderOptions(opts, backend, camera, err)) return kExitBadInput;
  std::vector<Scene> scenes;
  std::vector<std::string> folders;  // each lane's folder under --out (one lane: --out itself)
  if (!LoadRenderScenes(opts, scenes, folders, err)) return kExitBadInput;
  const auto lock = ClaimOutDir(opts.out_dir, err);
  if (!lock) return kExitBadInput;

  // The quarter car's runs are drawn while they run (the pipelined trace, render/README.md
  // "Pipelined"): each lane's run on its own thread, each frame drawn once every lane's trace has
  // passed its time. The car's runs (cheap at the car's 1 ms step) and any run of a C plug-in
  // (which runs in a worker process, app/parallel_runs.h) run first, as `run` does them.
  const bool pipelined = std::none_of(scenes.begin(), scenes.end(), [](const Scene& s) {
    return s.is_car() || !PluginLibraryPath(s).empty();
  });
  std::vector<RunResult> results(scenes.size());
  std::vector<TraceTable> traces(scenes.size());  // pipelined: the rows drawn from
  std::vector<std::unique_ptr<SharedTrace>> shared;
  Joined runs;  // declared after what its threads write, so joined before those go
  if (pipelined) {
    for (size_t i = 0; i < scenes.size(); ++i) {
      shared.push_back(std::make_unique<SharedTrace>());
      runs.threads.emplace_back([&scene = scenes[i], &sink = *shared.back()] {
        try {
          sink.Finish(RunScene(scene, &sink), nullptr);
        } catch (...) {
          sink.Finish({}, std::current_exception());
        }
      });
    }
  } else {
    try {
      results = RunScenes(scenes, opts.jobs);
    } catch (const std::exception& e) {
      err << "error: run failed: " << e.what() << "\n";
      return kExitRunFailed;
    }
  }
  // Takes the rows every lane has produced, until each holds a row past t_s or its run ended;
  // returns whether every run has ended. Throws RunFailure.
  std::vector<bool> ended(scenes.size(), !pipelined);
  const auto take = [&](double t_s, bool& grew) {
    grew = false;
    bool all = true;
    for (size_t i = 0; i < shared.size(); ++i) {
      if (!ended[i]) {
        bool g = false;
        try {
          ended[i] = shared[i]->Take(traces[i], t_s, g);
        } catch (const std::exception& e) {
          throw RunFailure(i, e.what());
        }
        if (ended[i]) results[i] = std::move(shared[i]->result());
        grew |= g;
      }
      all &= ended[i];
    }
    return all;
  };

  try {
    const fs::path dir(opts.out_dir);
    fs::create_directories(dir);
    const std::vector<RenderLane> lanes = BuildLanes(scenes, folders, results, traces, pipelined);
    const RenderDef def = BuildRenderDef(opts, camera, scenes, pipelined);
    auto context = CreateGlContext(backend, opts.width, opts.height);
    bool grew = false;
    bool all_ended = take(0.0, grew);  // the first rows: the renderer needs a row per lane
    Renderer renderer(*context, def, lanes);
    // The frame count, once every run has ended: until the last vehicle stops, plus the hold.
    const auto frame_count = [&] {
      return static_cast<long>(std::ceil((renderer.EndTime() + opts.hold_s) * opts.fps));
    };
    long n = all_ended ? frame_count() : -1;
    // The video's temporary file is removed by the SIGINT/SIGTERM handler, as every temporary
    // file of app/publish.h is: registered before the writer creates it.
    const struct TempSlot {
      int slot;
      ~TempSlot() { UnregisterTempPath(slot); }
    } video_slot{RegisterTempPath(VideoWriter::TempPathFor(dir / "video.mp4"))};
    VideoWriter video(dir / "video.mp4", opts.width, opts.height, opts.fps);
    if (opts.frames) fs::create_directories(dir / "frames");
    std::optional<ProgressBar> bar;
    if (n >= 0) bar.emplace("render", n);
    const Clock::time_point frames_started = Clock::now();
    for (long k = 0; n < 0 || k < n; ++k) {
      const double t = static_cast<double>(k) / opts.fps;
      if (!all_ended) {
        all_ended = take(t, grew);
        if (grew) renderer.TraceGrew();
        if (all_ended) {
          n = frame_count();
          bar.emplace("render", n, k);
          if (k >= n) break;
        }
      }
      const auto& img = renderer.Render(t);
      video.AddFrame(img.data());
      if (opts.frames) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05ld.png", k);
        WritePng(dir / "frames" / name, opts.width, opts.height, img.data());
      }
      if (bar) bar->Update(k + 1);
    }
    if (bar) bar->Finish();
    // Each lane's trace and summary, to temporary files published with the video, after it is
    // encoded: an interrupted render leaves the folder as it was, not new traces beside the
    // previous video.
    std::vector<std::unique_ptr<Publication>> pubs =
        StageLaneOutputs(dir, scenes, folders, results, traces, pipelined);
    // Then into place, in an order that never pairs an old video with new traces or a new video
    // with old ones: the old video goes first, the lanes' files next, the new video last. A
    // folder without video.mp4 holds an interrupted render.
    video.Finish();
    std::error_code ec;
    fs::remove(dir / "video.mp4", ec);
    if (ec)
      throw std::runtime_error("cannot remove " + (dir / "video.mp4").string() + ": " +
                               ec.message());
    for (auto& pub : pubs) pub->Commit();
    video.Close();
    // Frames per wall second, drawing and encoding, and for the whole command (runs included).
    const double frames_s = std::chrono::duration<double>(Clock::now() - frames_started).count(),
                 all_s = std::chrono::duration<double>(Clock::now() - started).count();
    char rate[96];
    std::snprintf(rate, sizeof rate,
                  " in %.1f s (%.1f frames/s; %.1f s, %.1f frames/s with the runs)", frames_s,
                  static_cast<double>(n) / frames_s, all_s, static_cast<double>(n) / all_s);
    out << "rendered " << n << " frames (" << opts.width << "x" << opts.height << " @ " << opts.fps
        << " fps, " << context->Name() << ", " << video.EncoderName() << ") to "
        << (dir / "video.mp4").string() << rate << "\n";
    PrintLaneStops(out, results, lanes);
  } catch (const GlContextError& e) {
    err << "error: " << e.what() << "\n";
    return kExitRunFailed;
  } catch (const RunFailure& e) {
    err << "error: run failed: " << e.what() << "\n";
    return kExitRunFailed;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace brakelab
