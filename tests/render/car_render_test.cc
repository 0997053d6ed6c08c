// The 4-wheel car in the renderer: backends agree, reference stills, the trace is
// untouched by rendering, the wheels are drawn where the trace puts them, and a distance label
// behind a vehicle is hidden by the depth test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "brakelab/app/commands.h"
#include "brakelab/app/parallel_runs.h"
#include "brakelab/app/render_command.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/render/renderer.h"
#include "brakelab/render/video_writer.h"
#include "brakelab/tests/render/run_and_render.h"
#include "brakelab/tests/support/braking_fixture.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

std::unique_ptr<GlContext> ContextOrNull(GlBackend b, int w, int h) {
  try {
    return CreateGlContext(b, w, h);
  } catch (const GlContextError&) {
    return nullptr;
  }
}

// scenes/car_split_mu.toml on the analytic double-track plant (fast, deterministic), with
// controller `name`, and individual ABS control (the references show the ABS car yawing).
struct CarRun {
  Scene scene;
  RunResult result;
};
const CarRun& SplitMu(const std::string& name) {
  static std::map<std::string, CarRun> runs;
  auto it = runs.find(name);
  if (it == runs.end()) {
    CarRun r;
    r.scene = WithController(
        LoadScene(BRAKELAB_SOURCE_DIR "/scenes/car_split_mu.toml",
                  // The oracle ECU: the reference images were drawn from it.
                  {"sim.plant=\"analytic\"", "abs.strategy=\"individual\"", "sensors.oracle=true"}),
        name);
    r.result = RunScene(r.scene);
    it = runs.emplace(name, std::move(r)).first;
  }
  return it->second;
}

RenderDef CarDef(int w, int h, CameraMode camera, bool hud, bool forces) {
  const Scene& s = SplitMu("ndo").scene;
  RenderDef d;
  d.width = w;
  d.height = h;
  d.camera = camera;
  d.title = "car_split_mu.toml";
  d.hud = hud;
  d.forces = forces;
  for (const SurfaceSpec& seg : s.road) d.road.push_back({seg.start_m, SurfaceLabel(seg)});
  for (const PatchSpec& p : s.patches) {
    d.patches.push_back({p.bounds.x_min_m, p.bounds.x_max_m, p.bounds.y_min_m, p.bounds.y_max_m,
                         SurfaceLabel(p.surface)});
  }
  return d;
}

RenderLane Lane(const std::string& name) {
  const CarRun& r = SplitMu(name);
  RenderLane l;
  l.label = name;
  l.trace = &r.result.trace;
  l.car = r.scene.car;
  return l;
}

int MaxChannel(const std::vector<std::uint8_t>& img, int w, int x, int y) {
  const size_t i = (static_cast<size_t>(y) * w + x) * 4;
  return std::max({img[i], img[i + 1], img[i + 2]});
}

// Pixels differing by more than 8/255 in any channel.
long Differing(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  long n = 0;
  for (size_t i = 0; i < a.size(); i += 4) {
    for (int c = 0; c < 3; ++c) {
      if (std::abs(int(a[i + c]) - int(b[i + c])) > 8) {
        ++n;
        break;
      }
    }
  }
  return n;
}

TEST(CarRenderer, GivesTheSameImageOnOsMesaAndEgl) {
  auto a = ContextOrNull(GlBackend::kOsMesa, 320, 180);
  if (!a) GTEST_SKIP() << "no OSMesa";
  const RenderDef def = CarDef(320, 180, CameraMode::kChase, true, true);
  const std::vector<std::uint8_t> img_a = Renderer(*a, def, {Lane("ndo")}).Render(1.2);
  a.reset();
  auto b = ContextOrNull(GlBackend::kEgl, 320, 180);
  if (!b) GTEST_SKIP() << "no EGL";
  const std::vector<std::uint8_t> img_b = Renderer(*b, def, {Lane("ndo")}).Render(1.2);
  EXPECT_EQ(img_a, img_b);
}

// Against tests/render/testdata/*.png (BRAKELAB_UPDATE_REFERENCE=1 rewrites them). Tolerance as
// for the quarter car's reference (render_test.cc): a pixel differs if a channel is off by more
// than 8/255, and at most 1 % may differ. llvmpipe's rasterisation and FreeType's anti-aliasing
// shift edges by a pixel across Mesa/FreeType versions and CPU paths; a moved camera, a missing
// wheel or a wrong material changes far more than 1 % (the car alone covers ~6 % of the still).
void ExpectMatchesReference(const std::vector<std::uint8_t>& img, int w, int h,
                            const std::string& name) {
  const fs::path ref = fs::path(BRAKELAB_SOURCE_DIR "/tests/render/testdata") / name;
  if (std::getenv("BRAKELAB_UPDATE_REFERENCE")) WritePng(ref, w, h, img.data());
  int rw = 0, rh = 0;
  const std::vector<std::uint8_t> expected = ReadPng(ref, rw, rh);
  ASSERT_EQ(rw, w);
  ASSERT_EQ(rh, h);
  EXPECT_LE(Differing(img, expected), w * h / 100) << name;
}

TEST(CarRenderer, MatchesTheReferenceStillOfTheChaseView) {
  auto ctx = ContextOrNull(GlBackend::kAuto, 320, 180);
  if (!ctx) GTEST_SKIP() << "no OpenGL backend";
  Renderer r(*ctx, CarDef(320, 180, CameraMode::kChase, true, true), {Lane("ndo")});
  ExpectMatchesReference(r.Render(1.2), 320, 180, "car_chase_reference.png");
}

// HUD off: the road, both cars, their skid marks and paths fill the frame.
TEST(CarRenderer, MatchesTheReferenceOfTheSplitScreenTopView) {
  auto ctx = ContextOrNull(GlBackend::kAuto, 320, 180);
  if (!ctx) GTEST_SKIP() << "no OpenGL backend";
  Renderer r(*ctx, CarDef(320, 180, CameraMode::kTop, false, true), {Lane("ndo"), Lane("lock")});
  ExpectMatchesReference(r.Render(1.5), 320, 180, "car_top_reference.png");
}

TEST(CarRenderCommand, LeavesTheCarTraceBitIdenticalToAPlainRun) {
  if (!ContextOrNull(GlBackend::kAuto, 64, 64)) GTEST_SKIP() << "no OpenGL backend";
  const auto traces =
      testing::RunAndRender(BRAKELAB_SOURCE_DIR "/scenes/car_split_mu.toml", "top",
                            fs::temp_directory_path() / "brakelab_car_render_test_same");
  EXPECT_GT(traces.run.size(), 100000u);  // the car's 59 columns over 3.5 s
  EXPECT_EQ(traces.run, traces.render);
}

// The hub positions from the trace alone (x, y, ψ) and the car's geometry (DeriveMassProperties),
// projected with the view's camera: a tire (near black) must be under each one. The same check
// at ψ mirrored (−ψ) must fail, so the test tells a wrong rotation from a right one.
TEST(CarRenderer, DrawsTheFourWheelsWhereTheTracePutsThem) {
  constexpr int kW = 640, kH = 360;
  auto ctx = ContextOrNull(GlBackend::kAuto, kW, kH);
  if (!ctx) GTEST_SKIP() << "no OpenGL backend";
  const CarRun& run = SplitMu("ndo");
  Renderer r(*ctx, CarDef(kW, kH, CameraMode::kTop, false, false), {Lane("ndo")});
  const TraceTable& tb = run.result.trace;
  const size_t row = 1000;  // t = 1.0 s: ψ ≈ 40°, the car drifting left
  const double t = tb.at(row, tb.Column("t_s"));
  const auto& img = r.Render(t);
  const double x = tb.at(row, tb.Column("x_m")), y = tb.at(row, tb.Column("y_m"));
  const double yaw = tb.at(row, tb.Column("yaw_deg")) * std::numbers::pi / 180.0;
  ASSERT_GT(std::abs(yaw), 0.4);
  const CarMassProperties mp = DeriveMassProperties(run.scene.car);
  auto dark_near = [&](double psi, int wheel) {
    const double hx = x + std::cos(psi) * mp.hub_x_m[wheel] - std::sin(psi) * mp.hub_y_m[wheel];
    const double hy = y + std::sin(psi) * mp.hub_x_m[wheel] + std::cos(psi) * mp.hub_y_m[wheel];
    const auto p = r.Project(0, hx, hy, run.scene.car.wheel_radius_m);
    int dark = 0;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int px = static_cast<int>(p[0]) + dx, py = static_cast<int>(p[1]) + dy;
        if (px >= 0 && px < kW && py >= 0 && py < kH) dark += MaxChannel(img, kW, px, py) < 35;
      }
    }
    return dark;
  };
  for (int w = 0; w < kCarWheels; ++w) {
    EXPECT_GE(dark_near(yaw, w), 3) << kCarWheelNames[w] << " wheel not at its hub";
  }
  int mirrored = 0;
  for (int w = 0; w < kCarWheels; ++w) mirrored += dark_near(-yaw, w) >= 3;
  EXPECT_LE(mirrored, 1) << "the wheels would also match a car yawed the other way";
}

// The quarter car's bug: "20 m" drawn over the body when the car passes the 20 m post. Side
// view, the car at 20 m: the 20 m label's anchor is behind the body, so switching the markers
// on changes no pixel of the label's box; the 25 m label, in the open, does change its box.
TEST(Renderer, HidesADistanceLabelBehindTheVehicle) {
  constexpr int kW = 640, kH = 360;
  auto ctx = ContextOrNull(GlBackend::kAuto, kW, kH);
  if (!ctx) GTEST_SKIP() << "no OpenGL backend";
  const RunResult run = testing::Brake(testing::Which::kAnalytic, MakeLockBrake({3000.0})).result;
  size_t i = 0;
  const std::vector<TraceRow> rows = QuarterRows(run.trace);
  while (i + 1 < rows.size() && rows[i].x_m < 20.0) ++i;
  const double t = rows[i].t_s;
  RenderDef def;
  def.width = kW;
  def.height = kH;
  def.road = {{0.0, "dry_asphalt"}};
  def.hud = false;
  RenderLane lane;
  lane.label = "lock";
  lane.trace = &run.trace;
  Renderer with(*ctx, def, {lane});
  const std::vector<std::uint8_t> a = with.Render(t);
  def.markers = false;
  Renderer without(*ctx, def, {lane});
  const std::vector<std::uint8_t> b = without.Render(t);
  // Label anchors as the renderer places them: on the far verge (the road is 4.5 m wide, the
  // post 0.4 m beyond), 0.15 m above a 0.8 m post (10 m) or a 0.5 m one (5 m).
  auto box_diff = [&](double mx, double top) {
    const auto p = with.Project(0, mx, 2.25 + 0.4, top + 0.15);
    long n = 0;
    for (int yy = static_cast<int>(p[1]) - 10; yy <= static_cast<int>(p[1]); ++yy) {
      for (int xx = static_cast<int>(p[0]) - 12; xx < static_cast<int>(p[0]) + 24; ++xx) {
        if (xx < 0 || xx >= kW || yy < 0 || yy >= kH) continue;
        const size_t k = (static_cast<size_t>(yy) * kW + xx) * 4;
        for (int c = 0; c < 3; ++c) {
          if (std::abs(int(a[k + c]) - int(b[k + c])) > 8) {
            ++n;
            break;
          }
        }
      }
    }
    return n;
  };
  EXPECT_GT(box_diff(25.0, 0.5), 10) << "the 25 m label should be drawn";
  EXPECT_EQ(box_diff(20.0, 0.8), 0) << "the 20 m label shows through the car";
}

}  // namespace
}  // namespace brakelab
