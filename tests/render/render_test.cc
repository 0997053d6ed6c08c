#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "brakelab/app/commands.h"
#include "brakelab/app/render_command.h"
#include "brakelab/render/renderer.h"
#include "brakelab/render/video_writer.h"
#include "brakelab/tests/render/run_and_render.h"
#include "brakelab/tests/support/braking_fixture.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

std::unique_ptr<GlContext> ContextOrSkip(int w, int h) {
  try {
    return CreateGlContext(GlBackend::kAuto, w, h);
  } catch (const GlContextError& e) {
    return nullptr;
  }
}

#define SKIP_WITHOUT_GL(ctx) \
  if (!(ctx)) GTEST_SKIP() << "no OpenGL backend (OSMesa or EGL) can start here"

RenderDef Def(int w, int h, CameraMode camera, std::vector<RoadStripe> road,
              const std::string& title, bool hud) {
  RenderDef d;
  d.width = w;
  d.height = h;
  d.camera = camera;
  d.road = std::move(road);
  d.title = title;
  d.hud = hud;
  return d;
}

std::vector<RenderLane> QuarterLane(const RunResult& run) {
  RenderLane l;
  l.label = "lock";
  l.trace = &run.trace;
  l.wheel_radius_m = 0.33;
  return {l};
}

RunResult LockedRun() {
  return testing::Brake(testing::Which::kAnalytic, MakeLockBrake({3000.0})).result;
}

struct Px {
  int r, g, b;
};
Px At(const std::vector<std::uint8_t>& img, int w, int x, int y) {
  const size_t i = (static_cast<size_t>(y) * w + x) * 4;
  return {img[i], img[i + 1], img[i + 2]};
}

TEST(Renderer, DrawsAnImageThatIsNotBlack) {
  auto ctx = ContextOrSkip(320, 180);
  SKIP_WITHOUT_GL(ctx);
  const RunResult run = LockedRun();
  Renderer r(*ctx, Def(320, 180, CameraMode::kSide, {{0.0, "dry_asphalt"}}, "test", true),
             QuarterLane(run));
  const auto& img = r.Render(0.5);
  long lit = 0;
  for (size_t i = 0; i < img.size(); i += 4) lit += (img[i] + img[i + 1] + img[i + 2]) > 60;
  EXPECT_GT(lit, static_cast<long>(img.size() / 4 / 2));
}

TEST(Renderer, ChangesTheImageAsTheStateChanges) {
  auto ctx = ContextOrSkip(320, 180);
  SKIP_WITHOUT_GL(ctx);
  const RunResult run = LockedRun();
  Renderer r(*ctx, Def(320, 180, CameraMode::kFixed, {{0.0, "dry_asphalt"}}, "test", false),
             QuarterLane(run));
  const std::vector<std::uint8_t> a = r.Render(0.0), b = r.Render(1.0);
  long differ = 0;
  for (size_t i = 0; i < a.size(); ++i) differ += a[i] != b[i];
  EXPECT_GT(differ, 500);  // the car moved ~16 m in the fixed view
}

TEST(Renderer, PutsTheSkyAtTheTopOfTheImage) {
  // Orientation: GL reads bottom-up; the renderer flips, so the sky (the clear colour, the top of
  // the world) is in the first rows and the ground in the last.
  auto ctx = ContextOrSkip(320, 180);
  SKIP_WITHOUT_GL(ctx);
  const RunResult run = LockedRun();
  Renderer r(*ctx, Def(320, 180, CameraMode::kSide, {{0.0, "dry_asphalt"}}, "test", false),
             QuarterLane(run));
  const auto& img = r.Render(0.2);
  const Px top = At(img, 320, 160, 2), bottom = At(img, 320, 160, 177);
  EXPECT_NEAR(top.r, 158, 3);  // clear colour (0.62, 0.78, 0.92)
  EXPECT_NEAR(top.g, 199, 3);
  EXPECT_NEAR(top.b, 235, 3);
  EXPECT_FALSE(std::abs(bottom.b - 235) < 10 && std::abs(bottom.g - 199) < 10)
      << "sky at the bottom";
}

TEST(Renderer, SamplesTheStateAtRestAfterTheStop) {
  auto ctx = ContextOrSkip(64, 64);
  SKIP_WITHOUT_GL(ctx);
  const RunResult run = LockedRun();
  Renderer r(*ctx, Def(64, 64, CameraMode::kSide, {{0.0, "dry_asphalt"}}, "t", false),
             QuarterLane(run));
  const LaneFrame f = r.Sample(0, QuarterRows(run.trace).back().t_s + 1.0);
  EXPECT_TRUE(f.stopped);
  EXPECT_DOUBLE_EQ(f.row.x_m, QuarterRows(run.trace).back().x_m);
  // Between two trace rows the state is interpolated linearly; at a row it is that row.
  const TraceRow a = QuarterRow(run.trace, 500), b = QuarterRow(run.trace, 501);
  EXPECT_DOUBLE_EQ(r.Sample(0, a.t_s).row.x_m, a.x_m);
  EXPECT_NEAR(r.Sample(0, 0.5 * (a.t_s + b.t_s)).row.x_m, 0.5 * (a.x_m + b.x_m), 1e-9);
}

TEST(RenderCommand, WritesAnMp4WithTheExpectedFrameCountAndDuration) {
  if (!ContextOrSkip(64, 64)) GTEST_SKIP() << "no OpenGL backend";
  const fs::path out = fs::temp_directory_path() / "brakelab_render_test_mp4";
  fs::remove_all(out);
  RenderOptions o;
  o.scene_path = BRAKELAB_SOURCE_DIR "/scenes/locked_wheel.toml";
  o.plant = "analytic";
  o.out_dir = out.string();
  o.width = 320;
  o.height = 180;
  o.fps = 30;
  o.frames = true;
  std::ostringstream so, se;
  ASSERT_EQ(RenderCommand(o, so, se), kExitOk) << se.str();
  const VideoInfo v = ProbeVideo(out / "video.mp4");
  // Locked wheel stops at 2.88 s; plus the 1 s hold: ceil(3.88 · 30) frames.
  std::ifstream summary(out / "summary.json");
  std::stringstream js;
  js << summary.rdbuf();
  const std::string j = js.str();
  const double t_stop = std::stod(j.substr(j.find("\"stopping_time_s\": ") + 19));
  const long expected = static_cast<long>(std::ceil((t_stop + 1.0) * 30));
  EXPECT_EQ(v.frames, expected);
  EXPECT_NEAR(v.duration_s, expected / 30.0, 1.0 / 30.0 + 1e-6);
  EXPECT_EQ(v.codec, "h264");
  EXPECT_EQ(v.pixel_format, "yuv420p");
  EXPECT_EQ(v.width, 320);
  EXPECT_TRUE(fs::exists(out / "frames" / "frame_00000.png"));
  EXPECT_TRUE(fs::exists(out / "trace.csv"));
}

// A small, short render of `controllers` into `out` (64x64 at 5 fps).
RenderOptions SmallRender(const fs::path& out, std::vector<std::string> controllers) {
  RenderOptions o;
  o.scene_path = BRAKELAB_SOURCE_DIR "/scenes/locked_wheel.toml";
  o.plant = "analytic";
  o.out_dir = out.string();
  o.width = 64;
  o.height = 64;
  o.fps = 5;
  o.jobs = 1;
  o.controllers = std::move(controllers);
  return o;
}

TEST(RenderCommand, WritesAPluginLanesRunInsideOutUnderTheLibrarysFileName) {
  if (!ContextOrSkip(64, 64)) GTEST_SKIP() << "no OpenGL backend";
  const fs::path out = fs::temp_directory_path() / "brakelab_render_test_plugin_lane";
  fs::remove_all(out);
  std::ostringstream so, se;
  ASSERT_EQ(RenderCommand(SmallRender(out, {"lock", "plugin:" BRAKELAB_PID_PLUGIN}), so, se),
            kExitOk)
      << se.str();
  EXPECT_TRUE(fs::exists(out / "lock" / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "plugin:libpid_plugin.so" / "summary.json"));
  // Nothing else: no folder nested after the library's path.
  std::vector<std::string> entries;
  for (const auto& e : fs::directory_iterator(out)) entries.push_back(e.path().filename());
  std::sort(entries.begin(), entries.end());
  EXPECT_EQ(entries, (std::vector<std::string>{"lock", "plugin:libpid_plugin.so", "video.mp4"}));
}

TEST(RenderCommand, RefusesAControllerGivenTwiceWithoutWritingAnything) {
  const fs::path out = fs::temp_directory_path() / "brakelab_render_test_twice";
  fs::remove_all(out);
  std::ostringstream so, se;
  EXPECT_EQ(RenderCommand(SmallRender(out, {"ndo", "ndo"}), so, se), kExitBadInput);
  EXPECT_NE(se.str().find("expected each controller once"), std::string::npos) << se.str();
  EXPECT_FALSE(fs::exists(out));
}

TEST(RenderCommand, PrintsNoDistanceRatioForALaneThatDidNotStop) {
  if (!ContextOrSkip(64, 64)) GTEST_SKIP() << "no OpenGL backend";
  const fs::path out = fs::temp_directory_path() / "brakelab_render_test_not_stopped";
  fs::remove_all(out);
  RenderOptions o = SmallRender(out, {});
  o.overrides = {"sim.max_time_s=0.5"};
  std::ostringstream so, se;
  ASSERT_EQ(RenderCommand(o, so, se), kExitOk) << se.str();
  EXPECT_NE(so.str().find("not stopped after"), std::string::npos) << so.str();
  EXPECT_EQ(so.str().find("distance ratio"), std::string::npos) << so.str();
}

TEST(RenderCommand, LeavesTheTraceBitIdenticalToAPlainRun) {
  if (!ContextOrSkip(64, 64)) GTEST_SKIP() << "no OpenGL backend";
  const auto traces =
      testing::RunAndRender(BRAKELAB_SOURCE_DIR "/scenes/paper_dry_asphalt_constant.toml", "side",
                            fs::temp_directory_path() / "brakelab_render_test_same");
  EXPECT_FALSE(traces.run.empty());
  EXPECT_EQ(traces.run, traces.render);
}

// The pipelined trace carries every column of the run's, a hydraulic brake's pressure and valve
// among them, not only the quarter car's first sixteen.
TEST(RenderCommand, LeavesAHydraulicBrakesTraceBitIdenticalToAPlainRun) {
  if (!ContextOrSkip(64, 64)) GTEST_SKIP() << "no OpenGL backend";
  const auto traces =
      testing::RunAndRender(BRAKELAB_SOURCE_DIR "/scenes/rule_based_hydraulic_dry_asphalt_20.toml",
                            "side", fs::temp_directory_path() / "brakelab_render_test_hydraulic");
  ASSERT_NE(traces.run.find("pressure_pa"), std::string::npos);
  EXPECT_EQ(traces.run, traces.render);
}

}  // namespace
}  // namespace brakelab

namespace brakelab {
namespace {

// A fixed state rendered at 320x180 against tests/testdata/render_reference.png.
// Tolerance: a pixel differs if any channel is off by more than 8/255, and at most 1 % of pixels
// may differ. llvmpipe's rasterisation and FreeType's anti-aliasing may shift edges by a pixel
// across Mesa/FreeType versions and CPU code paths (AVX2 vs AVX-512); a real regression (a moved
// camera, a missing object, a colour change) changes far more than 1 % of the image.
TEST(Renderer, MatchesTheReferenceImageOfAFixedState) {
  auto ctx = ContextOrSkip(320, 180);
  SKIP_WITHOUT_GL(ctx);
  const RunResult run = LockedRun();
  Renderer r(
      *ctx,
      Def(320, 180, CameraMode::kSide, {{0.0, "dry_asphalt"}, {20.0, "ice"}}, "reference", true),
      QuarterLane(run));
  const auto& img = r.Render(1.0);
  const fs::path ref = BRAKELAB_SOURCE_DIR "/tests/testdata/render_reference.png";
  if (std::getenv("BRAKELAB_UPDATE_REFERENCE")) WritePng(ref, 320, 180, img.data());
  int w = 0, h = 0;
  const std::vector<std::uint8_t> expected = ReadPng(ref, w, h);
  ASSERT_EQ(w, 320);
  ASSERT_EQ(h, 180);
  long differ = 0;
  for (size_t i = 0; i < img.size(); i += 4) {
    for (int c = 0; c < 3; ++c) {
      if (std::abs(int(img[i + c]) - int(expected[i + c])) > 8) {
        ++differ;
        break;
      }
    }
  }
  EXPECT_LE(differ, 320 * 180 / 100) << differ << " pixels differ";
}

TEST(Renderer, GivesTheSameImageOnOsMesaAndEgl) {
  std::unique_ptr<GlContext> a, b;
  try {
    a = CreateGlContext(GlBackend::kOsMesa, 160, 90);
  } catch (const GlContextError&) {
    GTEST_SKIP() << "no OSMesa";
  }
  const RunResult run = LockedRun();
  const std::vector<std::uint8_t> img_a =
      Renderer(*a, Def(160, 90, CameraMode::kSide, {{0.0, "dry_asphalt"}}, "t", true),
               QuarterLane(run))
          .Render(0.7);
  a.reset();
  try {
    b = CreateGlContext(GlBackend::kEgl, 160, 90);
  } catch (const GlContextError&) {
    GTEST_SKIP() << "no EGL";
  }
  const std::vector<std::uint8_t> img_b =
      Renderer(*b, Def(160, 90, CameraMode::kSide, {{0.0, "dry_asphalt"}}, "t", true),
               QuarterLane(run))
          .Render(0.7);
  EXPECT_EQ(img_a, img_b);
}

// The pipelined trace (render/README.md, "Pipelined"): a renderer whose trace grows as the run
// goes draws each frame as the renderer of the whole trace draws it, once the trace holds a row
// past the frame's time. The locked wheel's run exercises the skid marks, the wheel's angle and
// the strip charts, each built from the rows so far.
TEST(Renderer, DrawsAGrowingTraceAsTheWholeTraceDrawsIt) {
  auto ctx = ContextOrSkip(320, 180);
  SKIP_WITHOUT_GL(ctx);
  const RunResult run = LockedRun();
  RenderDef def = Def(320, 180, CameraMode::kSide, {{0.0, "dry_asphalt"}}, "grow", true);
  def.torque_range_nm = 3000.0;
  const double end = QuarterRows(run.trace).back().t_s;
  const std::vector<double> times = {0.0, 0.05, 0.4, 0.5 * end, end - 0.01, end + 0.5};
  std::vector<std::vector<std::uint8_t>> whole;
  {
    Renderer r(*ctx, def, QuarterLane(run));
    for (double t : times) whole.push_back(r.Render(t));
  }
  // The first n rows of the whole trace.
  const auto first_rows = [&](size_t n) {
    TraceTable t;
    t.columns = run.trace.columns;
    t.values.assign(run.trace.values.begin(),
                    run.trace.values.begin() + static_cast<std::ptrdiff_t>(n * t.columns.size()));
    return t;
  };
  RunResult growing;
  growing.trace = first_rows(1);
  Renderer r(*ctx, def, QuarterLane(growing));
  for (size_t k = 0; k < times.size(); ++k) {
    // The rows up to and including the first one past the frame's time.
    size_t n = growing.trace.rows();
    while (n < run.trace.rows() && QuarterRow(run.trace, n - 1).t_s <= times[k]) ++n;
    growing.trace = first_rows(n);
    r.TraceGrew();
    EXPECT_TRUE(r.Render(times[k]) == whole[k]) << "at t = " << times[k] << " s";
  }
  EXPECT_EQ(growing.trace.rows(), run.trace.rows());  // the last frames saw the whole trace
}

TEST(Renderer, RefusesToGrowATraceWithoutTheTorqueChartsRange) {
  auto ctx = ContextOrSkip(160, 90);
  SKIP_WITHOUT_GL(ctx);
  const RunResult run = LockedRun();
  Renderer r(*ctx, Def(160, 90, CameraMode::kSide, {{0.0, "dry_asphalt"}}, "t", true),
             QuarterLane(run));
  EXPECT_THROW(r.TraceGrew(), std::logic_error);
}

TEST(RenderCommand, RefusesAnUnknownBackendWithoutWritingAnything) {
  const fs::path out = fs::temp_directory_path() / "brakelab_render_test_bad_gl";
  fs::remove_all(out);
  RenderOptions o;
  o.scene_path = BRAKELAB_SOURCE_DIR "/scenes/locked_wheel.toml";
  o.gl = "vulkan";
  o.out_dir = out.string();
  std::ostringstream so, se;
  EXPECT_EQ(RenderCommand(o, so, se), kExitBadInput);
  EXPECT_NE(se.str().find("--gl"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace brakelab
