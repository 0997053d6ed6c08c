#include "brakelab/render/renderer.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <stdexcept>

#include "brakelab/render/gl_api.h"

namespace brakelab {
namespace {

// The smallest of 1, 1.5, 2, 3, 5, 6 × 10^k at or above x (x ≤ 0 gives 1): a chart axis top
// that reads in round numbers and splits into three ticks of round values (3000 → 0, 1000, 2000).
double NiceCeiling(double x) {
  if (!(x > 0)) return 1.0;
  const double decade = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {1.0, 1.5, 2.0, 3.0, 5.0, 6.0, 10.0}) {
    if (m * decade >= x * (1 - 1e-12)) return m * decade;
  }
  return 10.0 * decade;
}

using Mat4 = Eigen::Matrix4f;
using Vec3 = Eigen::Vector3f;
using Vec4 = Eigen::Vector4f;
constexpr float kPi = std::numbers::pi_v<float>;

constexpr const char* kFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
constexpr double kLaneSpacing_m = 3.5;
// The car's road strip: three 3.5 m lanes (edge lines at ±5.25 m) and a 1.75 m shoulder of the
// same surface each side. The physics road is unbounded in y (tire/road.h), so the
// surface is drawn past the lines: a car that drifts off the lane is still on that surface.
constexpr float kCarLaneHalf_m = 1.75f, kCarEdge_m = 5.25f, kCarStripHalf_m = 7.0f;
// Tire force arrows: metres per newton (1 m per 2.5 kN; a 3 kN wheel load at μ 1.1 gives 1.3 m).
constexpr float kMarkZ = 0.004f;  // road markings, shadows, skid marks: above the surface
constexpr float kForceScale_mpn = 1.0f / 2500.0f;

// --- small matrix helpers (column-major, as GL expects) -----------------------------------
Mat4 Perspective(float fovy_rad, float aspect, float n, float f) {
  const float t = 1.0f / std::tan(fovy_rad / 2);
  Mat4 m = Mat4::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (f + n) / (n - f);
  m(2, 3) = 2 * f * n / (n - f);
  m(3, 2) = -1;
  return m;
}

Mat4 LookAt(const Vec3& eye, const Vec3& at, const Vec3& up) {
  const Vec3 f = (at - eye).normalized(), s = f.cross(up).normalized(), u = s.cross(f);
  Mat4 m = Mat4::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

// Orthographic projection; depth maps eye z ∈ [−n, −f] to [−1, 1].
Mat4 Ortho(float l, float r, float b, float t, float n = -1.0f, float f = 1.0f) {
  Mat4 m = Mat4::Identity();
  m(0, 0) = 2 / (r - l);
  m(1, 1) = 2 / (t - b);
  m(2, 2) = -2 / (f - n);
  m(0, 3) = -(r + l) / (r - l);
  m(1, 3) = -(t + b) / (t - b);
  m(2, 3) = -(f + n) / (f - n);
  return m;
}

Mat4 Box(const Vec3& centre, const Vec3& size, float rot_y = 0.0f) {
  Eigen::Affine3f a =
      Eigen::Translation3f(centre) * Eigen::AngleAxisf(rot_y, Vec3::UnitY()) * Eigen::Scaling(size);
  return a.matrix();
}

// A flat rectangle on the road, [x0, x1] × [y0, y1] at height z (the unit cube, 1 mm thick).
Mat4 Flat(float x0, float x1, float y0, float y1, float z) {
  return Box(Vec3(0.5f * (x0 + x1), 0.5f * (y0 + y1), z), Vec3(x1 - x0, y1 - y0, 0.001f));
}

struct Color {
  float r, g, b, a = 1.0f;
};

// Surface materials: a base colour and a procedural pattern in the mesh shader (kMeshFs), so
// each reads at a glance: grain (dry asphalt), sheen streaks (wet), slabs (concrete), stones
// (cobblestone), speckle (snow), cracks and gloss (ice).
struct Material {
  Color color;
  int pattern;
};
Material SurfaceMaterial(const std::string& label) {
  static const std::map<std::string, Material> kMaterials = {
      {"dry_asphalt", {{0.22f, 0.22f, 0.24f}, 1}},
      {"wet_asphalt", {{0.13f, 0.16f, 0.22f}, 2}},
      {"dry_concrete", {{0.62f, 0.62f, 0.60f}, 3}},
      {"cobblestone_dry", {{0.52f, 0.42f, 0.32f}, 4}},
      {"cobblestone_wet", {{0.34f, 0.28f, 0.24f}, 4}},
      {"snow", {{0.93f, 0.95f, 0.98f}, 5}},
      {"ice", {{0.66f, 0.86f, 0.95f}, 6}}};
  const auto it = kMaterials.find(label);
  return it != kMaterials.end() ? it->second : Material{{0.45f, 0.30f, 0.55f}, 0};
}

const Color kLaneColors[] = {{0.85f, 0.20f, 0.15f}, {0.15f, 0.45f, 0.85f}, {0.95f, 0.65f, 0.10f},
                             {0.20f, 0.70f, 0.30f}, {0.60f, 0.25f, 0.75f}, {0.10f, 0.70f, 0.70f}};
// Per-wheel trace colours in the slip charts (fl, fr, rl, rr).
const Color kWheelColors[] = {
    {1.0f, 0.55f, 0.15f}, {0.25f, 0.85f, 1.0f}, {0.95f, 0.35f, 0.85f}, {0.55f, 0.95f, 0.30f}};
const Color kFxColor{1.0f, 0.25f, 0.2f}, kFyColor{0.25f, 1.0f, 0.35f};
// The HUD's panels (text, legend, charts): opaque, so that the scene is not shaded under them
// (Render masks their area in the depth buffer first).
const Color kPanelColor{0.09f, 0.11f, 0.14f, 1.0f};

// --- shaders -------------------------------------------------------------------------------
constexpr const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 nrm;
uniform mat4 mvp;
uniform mat4 model;
out vec3 n_world;
out vec3 p_world;
void main() {
  n_world = mat3(model) * nrm;
  p_world = (model * vec4(pos, 1.0)).xyz;
  gl_Position = mvp * vec4(pos, 1.0);
})";
// Compiled once per pattern and lighting (PATTERN and LIT defined in front of it, see
// MeshProgram): a branch on a uniform costs llvmpipe every branch's arithmetic on every pixel.
constexpr const char* kMeshFs = R"(
in vec3 n_world;
in vec3 p_world;
uniform vec4 color;
out vec4 frag;
// A hash of the cell without sin (llvmpipe's sin is a long polynomial): fract of products.
float hash(vec2 p) {
  vec3 q = fract(vec3(p.xyx) * 0.1031);
  q += dot(q, q.yzx + 33.33);
  return fract((q.x + q.y) * q.z);
}
// sin(t) to within 0.056 by two parabolas per period, for the same reason.
float psin(float t) {
  float u = fract(t * 0.15915494) * 2.0 - 1.0;
  return -4.0 * u * (1.0 - abs(u));
}
void main() {
  vec3 c = color.rgb;
  vec2 p = p_world.xy;
#if PATTERN == 1  // dry asphalt: 20 cm grain (finer noise costs x264 more than it shows)
  c *= 0.94 + 0.12 * hash(floor(p * 5.0));
#elif PATTERN == 2  // wet asphalt: glossy streaks along the road
  float s = 0.5 + 0.5 * psin(p.y * 2.3 + 1.7 * psin(p.x * 0.45));
  c = mix(c, vec3(0.50, 0.60, 0.75), 0.35 * s * s * s);
#elif PATTERN == 3  // concrete: 4 m slabs
  vec2 g = fract(p / vec2(4.0, 3.5));
  c *= min(g.x, g.y) < 0.012 ? 0.7 : 0.96 + 0.06 * hash(floor(p * 6.0));
#elif PATTERN == 4  // cobblestone: stones in a running bond, dark joints
  vec2 q = p / vec2(0.24, 0.16);
  q.x += 0.5 * mod(floor(q.y), 2.0);
  vec2 f = fract(q);
  float e = min(min(f.x, 1.0 - f.x) * 0.24, min(f.y, 1.0 - f.y) * 0.16);
  c *= e < 0.018 ? 0.5 : 0.82 + 0.36 * hash(floor(q));
#elif PATTERN == 5  // snow: bright, soft speckle
  c *= 0.92 + 0.08 * hash(floor(p * 9.0));
#elif PATTERN == 6  // ice: gloss bands and white cracks
  float k = psin(p.x * 1.1 + 2.0 * psin(p.y * 0.8));
  c = mix(c, vec3(1.0), smoothstep(0.994, 1.0, abs(k)) * 0.45);
  c = mix(c, vec3(0.85, 0.95, 1.0), 0.12 * (k + 1.0));
#endif
#if LIT
  vec3 l = normalize(vec3(-0.35, -0.55, 0.76));
  c *= 0.35 + 0.65 * max(dot(normalize(n_world), l), 0.0);
#endif
  frag = vec4(c, color.a);
})";
constexpr int kPatterns = 7;
// Mesh programs: pattern × {unlit, lit}; the lit plain one is bound between draws (mesh_prog).
constexpr int MeshProgramIndex(int pattern, bool lit) { return 2 * pattern + (lit ? 1 : 0); }
constexpr int kMeshPrograms = 2 * kPatterns, kDefaultMeshProgram = MeshProgramIndex(0, true);
// Per-vertex colour (skid marks, the path, force arrows).
constexpr const char* kRibbonVs = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec4 col;
uniform mat4 mvp;
out vec4 v_col;
void main() { v_col = col; gl_Position = mvp * vec4(pos, 1.0); })";
constexpr const char* kRibbonFs = R"(#version 330 core
in vec4 v_col;
out vec4 frag;
void main() { frag = v_col; })";
// HUD in pixels. `depth` places world labels (distance markers) at their anchor's depth, so the
// depth test hides a label behind the car (rather than drawing "20 m" over the body).
// The HUD's vertices carry their colour and depth, so a whole HUD is a few draws (HudBatch).
constexpr const char* kHudVs = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec2 uv;
layout(location = 2) in vec4 col;
uniform mat4 proj;
out vec2 tex_uv;
out vec4 v_col;
void main() {
  tex_uv = uv;
  v_col = col;
  vec4 p = proj * vec4(pos.xy, 0.0, 1.0);
  gl_Position = vec4(p.xy, pos.z, 1.0);
})";
// Two programs (TEXTURED 1: glyphs from the atlas; 0: flat panels and lines), not a branch:
// llvmpipe would sample the atlas for every panel pixel.
constexpr const char* kHudFs = R"(
in vec2 tex_uv;
in vec4 v_col;
uniform sampler2D atlas;
out vec4 frag;
void main() {
#if TEXTURED
  frag = vec4(v_col.rgb, v_col.a * texture(atlas, tex_uv).r);
#else
  frag = v_col;
#endif
})";

// The car trace's columns (sim/car_run.cc), looked up once by name.
constexpr const char* kWheelColumnNames[] = {"omega_radps",    "slip", "slip_ref",
                                             "slip_angle_deg", "mu",   "fx_n",
                                             "fy_n",           "fz_n", "brake_torque_nm"};
enum WheelCol { kOmega, kSlip, kSlipRef, kSlipAngle, kMu, kFx, kFy, kFz, kTorque, kWheelCols };
struct CarColumns {
  size_t t, x, y, v, yaw, yaw_rate, pitch, roll, steer;
  std::array<std::array<size_t, kWheelCols>, kCarWheels> w;
  explicit CarColumns(const TraceTable& tb)
      : t(tb.Column("t_s")),
        x(tb.Column("x_m")),
        y(tb.Column("y_m")),
        v(tb.Column("v_mps")),
        yaw(tb.Column("yaw_deg")),
        yaw_rate(tb.Column("yaw_rate_degps")),
        pitch(tb.Column("pitch_deg")),
        roll(tb.Column("roll_deg")),
        steer(tb.Column("steer_deg")) {
    for (int i = 0; i < kCarWheels; ++i) {
      for (int c = 0; c < kWheelCols; ++c) {
        w[i][c] = tb.Column(std::string(kCarWheelNames[i]) + "_" + kWheelColumnNames[c]);
      }
    }
  }
};
constexpr double kRad = std::numbers::pi / 180.0;

// A convex x–z profile extruded across y (half-width hw_bottom at the lowest point, hw_top at
// the highest: the tumblehome of a car's cabin). Triangles with outward normals, 6 floats each.
void Prism(const std::vector<std::array<float, 2>>& profile, float hw_bottom, float hw_top,
           std::vector<float>& v) {
  float z_lo = 1e9f, z_hi = -1e9f;
  Vec3 centroid = Vec3::Zero();
  for (const auto& p : profile) {
    z_lo = std::min(z_lo, p[1]);
    z_hi = std::max(z_hi, p[1]);
    centroid += Vec3(p[0], 0, p[1]);
  }
  centroid /= static_cast<float>(profile.size());
  auto at = [&](size_t i, float side) {
    const auto& p = profile[i % profile.size()];
    const float s = (p[1] - z_lo) / std::max(z_hi - z_lo, 1e-6f);
    return Vec3(p[0], side * (hw_bottom + s * (hw_top - hw_bottom)), p[1]);
  };
  auto tri = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    Vec3 n = (b - a).cross(c - a).normalized();
    if (n.dot((a + b + c) / 3 - centroid) < 0) n = -n;
    for (const Vec3* q : {&a, &b, &c})
      v.insert(v.end(), {q->x(), q->y(), q->z(), n.x(), n.y(), n.z()});
  };
  for (float side : {-1.0f, 1.0f}) {
    for (size_t i = 1; i + 1 < profile.size(); ++i) tri(at(0, side), at(i, side), at(i + 1, side));
  }
  for (size_t i = 0; i < profile.size(); ++i) {
    tri(at(i, -1), at(i + 1, -1), at(i + 1, 1));
    tri(at(i, -1), at(i + 1, 1), at(i, 1));
  }
}

// Quad strip helpers for the per-vertex-colour buffers (7 floats: x y z r g b a).
void PushVertex(std::vector<float>& v, float x, float y, float z, const Color& c) {
  v.insert(v.end(), {x, y, z, c.r, c.g, c.b, c.a});
}
// A ground segment from (x0, y0) to (x1, y1), `width` wide, as two triangles.
void PushSegment(std::vector<float>& v, float x0, float y0, float x1, float y1, float width,
                 float z, const Color& c0, const Color& c1) {
  float dx = x1 - x0, dy = y1 - y0;
  const float len = std::hypot(dx, dy);
  if (len < 1e-6f) return;
  const float nx = -dy / len * 0.5f * width, ny = dx / len * 0.5f * width;
  PushVertex(v, x0 + nx, y0 + ny, z, c0);
  PushVertex(v, x0 - nx, y0 - ny, z, c0);
  PushVertex(v, x1 - nx, y1 - ny, z, c1);
  PushVertex(v, x0 + nx, y0 + ny, z, c0);
  PushVertex(v, x1 - nx, y1 - ny, z, c1);
  PushVertex(v, x1 + nx, y1 + ny, z, c1);
}
// An arrow on the ground from (x, y) along (fx, fy) [m]: shaft and head.
void PushArrow(std::vector<float>& v, float x, float y, float dx, float dy, float z,
               const Color& c) {
  const float len = std::hypot(dx, dy);
  if (len < 0.03f) return;
  const float ux = dx / len, uy = dy / len, head = std::min(0.25f, 0.5f * len);
  const float sx = x + dx - ux * head, sy = y + dy - uy * head;
  PushSegment(v, x, y, sx, sy, 0.07f, z, c, c);
  const float hw = 0.13f;
  PushVertex(v, sx - uy * hw, sy + ux * hw, z, c);
  PushVertex(v, sx + uy * hw, sy - ux * hw, z, c);
  PushVertex(v, x + dx, y + dy, z, c);
}

// A road marking: the rectangle [x0, x1] × [y0, y1] just above the surface.
void Mark(std::vector<float>& v, float x0, float x1, float y0, float y1, const Color& c) {
  for (const auto& [x, y] : {std::pair{x0, y0}, {x1, y0}, {x1, y1}, {x0, y0}, {x1, y1}, {x0, y1}})
    PushVertex(v, x, y, kMarkZ, c);
}

// A GL sub-rectangle of the image (GL's origin: bottom-left).
struct View {
  int x = 0, y = 0, w = 1, h = 1;
};

std::string Metres(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%g m", m);
  return b;
}

}  // namespace

CameraMode ParseCameraMode(const std::string& name) {
  if (name == "side") return CameraMode::kSide;
  if (name == "chase") return CameraMode::kChase;
  if (name == "top") return CameraMode::kTop;
  if (name == "orbit") return CameraMode::kOrbit;
  if (name == "fixed") return CameraMode::kFixed;
  throw std::invalid_argument("--camera: expected chase, side, top, orbit or fixed, got '" + name +
                              "'");
}

struct Renderer::Impl {
  // What a car lane precomputes from its table: columns, geometry, wheel spin angles, and the
  // skid marks and path as ground ribbons uploaded once (drawn up to the frame's row).
  struct CarLane {
    CarColumns cols;
    CarMassProperties mp;
    double radius_m, cg_height_m;
    std::vector<std::array<double, kCarWheels>> spin;  // ∫ω dt per row
    GLuint skid_vao = 0, skid_vbo = 0, path_vao = 0, path_vbo = 0;
    std::vector<GLsizei> skid_upto, path_upto;  // vertices laid down by row i
    GLuint paint_vao = 0, paint_vbo = 0, glass_vao = 0, glass_vbo = 0;
    GLsizei paint_n = 0, glass_n = 0;
    // Body, in the CG frame (x forward, z up from the CG): half width, front and rear ends,
    // sill, belt line and roof heights, the cabin's roof extent.
    float hw, front, rear, zs, zb, zr, roof_front, roof_rear, roof_hw;
    explicit CarLane(const RenderLane& l) : cols(*l.trace), mp(DeriveMassProperties(*l.car)) {}
  };

  GlApi gl;
  RenderDef def;
  std::vector<RenderLane> lanes;
  std::vector<std::vector<TraceRow>> quarter_rows;  // quarter car: its trace's rows (per lane)
  std::vector<std::vector<double>> angles;          // quarter car: wheel angle per row
  std::vector<std::vector<std::pair<double, double>>> skids;  // quarter car: [x0, x1] per lane
  std::vector<std::unique_ptr<CarLane>> cars;                 // null for a quarter-car lane
  bool car_scene = false;
  bool patches_cover_strip = false;  // the car's segments are all under patches
  GLuint fbo = 0, color_rb = 0, depth_rb = 0;
  GLuint mesh_prog = 0, ribbon_prog = 0;
  std::array<GLuint, 2> hud_progs{};  // plain, textured
  struct HudUniforms {
    GLint proj, atlas;
  };
  std::array<HudUniforms, 2> hu{};
  float hud_depth = -1.0f;  // NDC depth of the HUD quads (world labels: their anchor's)
  float hud_line_width = 1.0f;
  // The HUD as recorded since BeginHud, drawn by FlushHud in the recorded order: llvmpipe pays
  // ~30 µs of the calling thread per draw, and a split-screen car HUD is ~120 rectangles, strings
  // and lines. Consecutive pieces with the same program, primitive and line width share one draw,
  // so the image is the one separate draws would give.
  struct HudDraw {
    int textured;
    GLenum mode;
    float line_width;
    GLint first;
    GLsizei count;
  };
  static constexpr int kHudFloats = 9;  // x, y [px], depth [NDC], u, v, r, g, b, a
  std::vector<float> hud_v;
  std::vector<HudDraw> hud_draws;
  std::vector<std::array<float, 4>> hud_panels;    // x, y, w, h [px] of the recorded panels
  std::array<GLuint, kMeshPrograms> mesh_progs{};  // mesh_prog: kDefaultMeshProgram
  GLuint cube_vao = 0, cube_vbo = 0, cyl_vao = 0, cyl_vbo = 0, disc_vao = 0, disc_vbo = 0;
  GLuint hud_vao = 0, hud_vbo = 0, atlas = 0, dyn_vao = 0, dyn_vbo = 0;
  GLsizei cube_n = 0, cyl_n = 0, disc_n = 0;
  struct Glyph {
    float u0, v0, u1, v1, w, h, left, top, advance;
  };
  std::map<unsigned, Glyph> glyphs;
  float line_height = 16;
  double peak_torque_nm = 0.0;     // over every lane's trace
  double torque_axis_nm = 3000.0;  // top of the torque chart: NiceCeiling(peak)
  double yaw_rate_axis_degps = 10.0, steer_axis_deg = 5.0;
  std::vector<std::uint8_t> pixels, flipped;
  Mat4 view_proj;
  std::vector<Mat4> lane_view_proj;  // per lane, from the last Render (Project)
  std::vector<View> lane_view;
  struct MeshUniforms {
    GLint mvp, model, color;
  };
  std::array<MeshUniforms, kMeshPrograms> mu{};
  struct Uniforms {
    GLint ribbon_mvp;
  } u{};

  Impl(GlContext& ctx, const RenderDef& d, std::vector<RenderLane> l)
      : gl(ctx), def(d), lanes(std::move(l)) {
    if (lanes.empty()) throw std::invalid_argument("renderer: no lanes");
    for (const RenderLane& lane : lanes) {
      if (lane.is_car()) {
        if (!lane.trace || lane.trace->rows() == 0) {
          throw std::invalid_argument("renderer: empty trace");
        }
        car_scene = true;
        quarter_rows.emplace_back();
        angles.emplace_back();
        skids.emplace_back();
        cars.push_back(std::make_unique<CarLane>(lane));
        PrepareCar(lane, *cars.back());
        continue;
      }
      cars.push_back(nullptr);
      if (!lane.trace || lane.trace->rows() == 0) {
        throw std::invalid_argument("renderer: empty trace");
      }
      quarter_rows.emplace_back();
      angles.emplace_back();
      skids.emplace_back();
      PrepareQuarter(angles.size() - 1);
    }
    for (const RenderLane& lane : lanes) {
      if (lane.is_car() != car_scene)
        throw std::invalid_argument("renderer: the lanes mix the quarter car and the car");
    }
    torque_axis_nm = NiceCeiling(def.torque_range_nm > 0 ? def.torque_range_nm : peak_torque_nm);
    // Patches over all x that together cover the car's strip (split-μ's two halves) hide the
    // segments entirely: those are not drawn.
    std::vector<std::pair<double, double>> spans;
    for (const RoadPatchStripe& p : def.patches) {
      if (std::isinf(p.x_min_m) && p.x_min_m < 0 && std::isinf(p.x_max_m) && p.x_max_m > 0)
        spans.push_back({p.y_min_m, p.y_max_m});
    }
    std::sort(spans.begin(), spans.end());
    double covered = -kCarStripHalf_m;
    for (const auto& [lo, hi] : spans) {
      if (lo <= covered) covered = std::max(covered, hi);
    }
    patches_cover_strip = car_scene && covered >= kCarStripHalf_m;
    CreateTargets();
    mesh_prog = MeshProgram(kDefaultMeshProgram);
    for (int t = 0; t < 2; ++t) {
      const std::string fs = "#version 330 core\n#define TEXTURED " + std::to_string(t) + kHudFs;
      const GLuint p = Program(kHudVs, fs.c_str());
      hud_progs[t] = p;
      hu[t] = {gl.GetUniformLocation(p, "proj"), gl.GetUniformLocation(p, "atlas")};
    }
    ribbon_prog = Program(kRibbonVs, kRibbonFs);
    u.ribbon_mvp = gl.GetUniformLocation(ribbon_prog, "mvp");
    CreateMeshes();
    for (size_t k = 0; k < lanes.size(); ++k) {
      if (cars[k]) UploadCar(*cars[k]);
    }
    CreateFont();
    pixels.resize(static_cast<size_t>(def.width) * def.height * 4);
    flipped.resize(pixels.size());
    lane_view_proj.assign(lanes.size(), Mat4::Identity());
    lane_view.assign(lanes.size(), View{0, 0, def.width, def.height});
  }

  ~Impl() {
    for (GLuint p : mesh_progs) {
      if (p != 0) gl.DeleteProgram(p);
    }
    for (GLuint p : hud_progs) gl.DeleteProgram(p);
    gl.DeleteProgram(ribbon_prog);
    std::vector<GLuint> vaos = {cube_vao, cyl_vao, disc_vao, hud_vao, dyn_vao};
    std::vector<GLuint> vbos = {cube_vbo, cyl_vbo, disc_vbo, hud_vbo, dyn_vbo};
    for (const auto& c : cars) {
      if (!c) continue;
      vaos.insert(vaos.end(), {c->skid_vao, c->path_vao, c->paint_vao, c->glass_vao});
      vbos.insert(vbos.end(), {c->skid_vbo, c->path_vbo, c->paint_vbo, c->glass_vbo});
    }
    gl.DeleteVertexArrays(static_cast<GLsizei>(vaos.size()), vaos.data());
    gl.DeleteBuffers(static_cast<GLsizei>(vbos.size()), vbos.data());
    gl.DeleteTextures(1, &atlas);
    gl.DeleteRenderbuffers(1, &color_rb);
    gl.DeleteRenderbuffers(1, &depth_rb);
    gl.DeleteFramebuffers(1, &fbo);
  }

  // A quarter-car lane's wheel angle per row (∫ω dt, trapezoidal) and skid marks (where the
  // wheel is locked, ωR < 0.05 v, or slip passes 0.3), from its trace as it is now: each row's
  // values depend only on the rows before it, so a trace that grew gives the values the whole
  // trace gives for the rows it has (TraceGrew).
  void PrepareQuarter(size_t k) {
    const RenderLane& lane = lanes[k];
    // The rows as TraceRow, the ones the trace gained since the last call appended.
    std::vector<TraceRow>& tr = quarter_rows[k];
    const std::vector<TraceRow> more = QuarterRows(*lane.trace, tr.size());
    tr.insert(tr.end(), more.begin(), more.end());
    std::vector<double>& a = angles[k];
    a.assign(tr.size(), 0.0);
    for (size_t i = 1; i < tr.size(); ++i) {
      a[i] = a[i - 1] +
             0.5 * (tr[i].omega_radps + tr[i - 1].omega_radps) * (tr[i].t_s - tr[i - 1].t_s);
    }
    std::vector<std::pair<double, double>>& sk = skids[k];
    sk.clear();
    bool on = false;
    for (const TraceRow& r : tr) {
      const bool skid = (r.omega_radps * lane.wheel_radius_m < 0.05 * r.v_mps) || r.slip > 0.3;
      if (skid && !on) sk.push_back({r.x_m, r.x_m});
      if (skid) sk.back().second = r.x_m;
      on = skid;
    }
    for (const TraceRow& r : tr) peak_torque_nm = std::max(peak_torque_nm, r.brake_torque_nm);
  }

  // The car's spin angles, body proportions, skid marks and path (CPU side; UploadCar sends
  // the ribbons to GL once the context's objects exist).
  std::vector<std::vector<float>> car_skid_v, car_path_v;
  void PrepareCar(const RenderLane& lane, CarLane& c) {
    const TraceTable& tb = *lane.trace;
    const CarColumns& k = c.cols;
    const CarDef& car = *lane.car;
    c.radius_m = car.wheel_radius_m;
    c.cg_height_m = car.cg_height_m;
    const size_t n = tb.rows();
    c.spin.assign(n, {});
    for (size_t i = 1; i < n; ++i) {
      const double dt = tb.at(i, k.t) - tb.at(i - 1, k.t);
      for (int w = 0; w < kCarWheels; ++w) {
        c.spin[i][w] =
            c.spin[i - 1][w] + 0.5 * (tb.at(i, k.w[w][kOmega]) + tb.at(i - 1, k.w[w][kOmega])) * dt;
      }
    }
    for (size_t i = 0; i < n; ++i) {
      peak_torque_nm = std::max(peak_torque_nm, tb.at(i, k.w[0][kTorque]));
      yaw_rate_axis_degps = std::max(yaw_rate_axis_degps, std::abs(tb.at(i, k.yaw_rate)));
      steer_axis_deg = std::max(steer_axis_deg, std::abs(tb.at(i, k.steer)));
    }
    yaw_rate_axis_degps = NiceCeiling(yaw_rate_axis_degps);
    steer_axis_deg = NiceCeiling(steer_axis_deg);
    // Body proportions (docs/design.md §9 frames): the wheelbase and axle positions from the CG
    // (a, b), overhangs of 2.4 R in front and 2.2 R behind, half width T/2 + 0.07 m (the tires'
    // outer faces stand 3 cm proud, as under wheel arches), the belt line and roof above the CG
    // height h. Heights here are above the road; the mesh is built relative to the CG.
    const float a = static_cast<float>(c.mp.a_m), b = static_cast<float>(c.mp.b_m);
    const float r = static_cast<float>(car.wheel_radius_m), h = static_cast<float>(car.cg_height_m);
    c.hw = static_cast<float>(0.5 * car.track_width_m) + 0.07f;
    c.front = a + 2.4f * r;
    c.rear = -b - 2.2f * r;
    c.zs = 0.45f * r;
    c.zb = h + 0.28f;
    c.zr = h + 0.82f;
    c.roof_front = a - 0.55f - 0.8f;
    c.roof_rear = -b + 0.15f;
    c.roof_hw = c.hw - 0.18f;
    // Skid marks: one ribbon per wheel from its contact point (hub position rotated by ψ), a
    // segment every 20 cm of travel (3 mm from the arc at the 1.5 m radius of a spinning car's
    // wheel: a tenth of a pixel in `top`; llvmpipe pays per triangle on the calling thread),
    // darkness from the combined slip |(κ, sin α)| (0 below 0.05, full black at 0.5 and beyond):
    // ABS's λ ≈ 0.1 leaves a faint trace, a locked wheel a black one.
    std::vector<float>& sv = car_skid_v.emplace_back();
    std::vector<float>& pv = car_path_v.emplace_back();
    c.skid_upto.assign(n, 0);
    c.path_upto.assign(n, 0);
    std::array<float, kCarWheels> lx{}, ly{}, la{};
    float px = 0, py = 0;
    const Color lane_color = kLaneColors[(cars.size() - 1) % std::size(kLaneColors)];
    for (size_t i = 0; i < n; ++i) {
      const double x = tb.at(i, k.x), y = tb.at(i, k.y), yaw = tb.at(i, k.yaw) * kRad;
      const double cs = std::cos(yaw), sn = std::sin(yaw);
      for (int w = 0; w < kCarWheels; ++w) {
        const float cx = static_cast<float>(x + cs * c.mp.hub_x_m[w] - sn * c.mp.hub_y_m[w]);
        const float cy = static_cast<float>(y + sn * c.mp.hub_x_m[w] + cs * c.mp.hub_y_m[w]);
        const double slide =
            std::hypot(tb.at(i, k.w[w][kSlip]), std::sin(tb.at(i, k.w[w][kSlipAngle]) * kRad));
        const float alpha = static_cast<float>(std::clamp((slide - 0.05) / 0.45, 0.0, 1.0)) * 0.85f;
        if (i == 0) {
          lx[w] = cx, ly[w] = cy, la[w] = alpha;
          continue;
        }
        if (std::hypot(cx - lx[w], cy - ly[w]) < 0.2f) continue;
        if (la[w] > 0.01f || alpha > 0.01f) {
          PushSegment(sv, lx[w], ly[w], cx, cy, 0.2f, kMarkZ, {0.03f, 0.03f, 0.03f, la[w]},
                      {0.03f, 0.03f, 0.03f, alpha});
        }
        lx[w] = cx, ly[w] = cy, la[w] = alpha;
      }
      c.skid_upto[i] = static_cast<GLsizei>(sv.size() / 7);
      const float fx = static_cast<float>(x), fy = static_cast<float>(y);
      if (i == 0) {
        px = fx, py = fy;
      } else if (std::hypot(fx - px, fy - py) >= 0.1f) {
        PushSegment(pv, px, py, fx, fy, 0.08f, kMarkZ, lane_color, lane_color);
        px = fx, py = fy;
      }
      c.path_upto[i] = static_cast<GLsizei>(pv.size() / 7);
    }
  }

  void UploadRibbon(const std::vector<float>& v, GLuint& vao, GLuint& vbo) {
    gl.GenVertexArrays(1, &vao);
    gl.BindVertexArray(vao);
    gl.GenBuffers(1, &vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(),
                  GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
                           reinterpret_cast<void*>(3 * sizeof(float)));
  }

  void UploadCar(CarLane& c) {
    size_t idx = 0;
    for (size_t k = 0; k < cars.size(); ++k) {
      if (cars[k].get() == &c) break;
      if (cars[k]) ++idx;
    }
    UploadRibbon(car_skid_v[idx], c.skid_vao, c.skid_vbo);
    UploadRibbon(car_path_v[idx], c.path_vao, c.path_vbo);
    const float h = static_cast<float>(c.cg_height_m);
    // Lower body: bumper-high nose, bonnet rising to the belt line, flat boot, in the CG frame.
    std::vector<float> v;
    Prism({{c.rear, c.zs - h},
           {c.front, c.zs - h},
           {c.front, c.zs + 0.34f - h},
           {c.front - 0.75f, c.zb - h},
           {c.rear + 0.12f, c.zb - h},
           {c.rear, c.zb - 0.12f - h}},
          c.hw, c.hw, v);
    c.paint_n = static_cast<GLsizei>(v.size() / 6);
    Upload(v, c.paint_vao, c.paint_vbo, 6, 3);
    // Cabin (glass): windscreen from the bonnet's end up to the roof, rear window down to the boot.
    v.clear();
    Prism({{c.rear + 0.45f, c.zb - h - 0.01f},
           {c.front - 0.85f, c.zb - h - 0.01f},
           {c.roof_front, c.zr - h},
           {c.roof_rear, c.zr - h}},
          c.hw - 0.04f, c.roof_hw, v);
    c.glass_n = static_cast<GLsizei>(v.size() / 6);
    Upload(v, c.glass_vao, c.glass_vbo, 6, 3);
  }
  void CreateTargets() {
    gl.GenFramebuffers(1, &fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.GenRenderbuffers(1, &color_rb);
    gl.BindRenderbuffer(GL_RENDERBUFFER, color_rb);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, def.width, def.height);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
    gl.GenRenderbuffers(1, &depth_rb);
    gl.BindRenderbuffer(GL_RENDERBUFFER, depth_rb);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, def.width, def.height);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw GlContextError("renderer: framebuffer incomplete");
    }
  }

  GLuint Shader(GLenum type, const char* src) {
    const GLuint s = gl.CreateShader(type);
    gl.ShaderSource(s, 1, &src, nullptr);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[1024];
      gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
      throw GlContextError(std::string("renderer: shader compile failed: ") + log);
    }
    return s;
  }

  // A mesh program (MeshProgramIndex), compiled on first use (llvmpipe compiles each program
  // with LLVM: ~0.1 s, so only the patterns a scene shows).
  GLuint MeshProgram(int index) {
    if (mesh_progs[index] == 0) {
      const std::string fs = "#version 330 core\n#define PATTERN " + std::to_string(index / 2) +
                             "\n#define LIT " + std::to_string(index % 2) + kMeshFs;
      const GLuint p = Program(kMeshVs, fs.c_str());
      mesh_progs[index] = p;
      mu[index] = {gl.GetUniformLocation(p, "mvp"), gl.GetUniformLocation(p, "model"),
                   gl.GetUniformLocation(p, "color")};
    }
    return mesh_progs[index];
  }

  GLuint Program(const char* vs, const char* fs) {
    const GLuint p = gl.CreateProgram(), v = Shader(GL_VERTEX_SHADER, vs),
                 f = Shader(GL_FRAGMENT_SHADER, fs);
    gl.AttachShader(p, v);
    gl.AttachShader(p, f);
    gl.LinkProgram(p);
    gl.DeleteShader(v);
    gl.DeleteShader(f);
    GLint ok = 0;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) throw GlContextError("renderer: shader link failed");
    return p;
  }

  void Upload(const std::vector<float>& v, GLuint& vao, GLuint& vbo, int per_vertex, int attr1) {
    gl.GenVertexArrays(1, &vao);
    gl.BindVertexArray(vao);
    gl.GenBuffers(1, &vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(),
                  GL_STATIC_DRAW);
    const GLsizei stride = per_vertex * sizeof(float);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, per_vertex - attr1, GL_FLOAT, GL_FALSE, stride, nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(
        1, attr1, GL_FLOAT, GL_FALSE, stride,
        reinterpret_cast<void*>(static_cast<uintptr_t>((per_vertex - attr1) * sizeof(float))));
  }

  void CreateMeshes() {
    std::vector<float> v;
    auto tri = [&v](const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n) {
      for (const Vec3* p : {&a, &b, &c})
        v.insert(v.end(), {p->x(), p->y(), p->z(), n.x(), n.y(), n.z()});
    };
    // Unit cube centred at the origin.
    for (int axis = 0; axis < 3; ++axis) {
      for (float sgn : {-1.0f, 1.0f}) {
        Vec3 n = Vec3::Zero();
        n[axis] = sgn;
        Vec3 u = Vec3::Zero(), w = Vec3::Zero();
        u[(axis + 1) % 3] = 0.5f;
        w[(axis + 2) % 3] = 0.5f;
        const Vec3 c = 0.5f * n;
        if (sgn < 0) std::swap(u, w);
        tri(c - u - w, c + u - w, c + u + w, n);
        tri(c - u - w, c + u + w, c - u + w, n);
      }
    }
    cube_n = static_cast<GLsizei>(v.size() / 6);
    Upload(v, cube_vao, cube_vbo, 6, 3);
    // Cylinder along y: radius 1, length 1.
    v.clear();
    constexpr int kSides = 40;
    for (int i = 0; i < kSides; ++i) {
      const float a0 = 2 * std::numbers::pi_v<float> * i / kSides,
                  a1 = 2 * std::numbers::pi_v<float> * (i + 1) / kSides;
      const Vec3 p0(std::cos(a0), 0, std::sin(a0)), p1(std::cos(a1), 0, std::sin(a1));
      const Vec3 h(0, 0.5f, 0);
      tri(p0 - h, p1 - h, p1 + h, 0.5f * (p0 + p1));
      tri(p0 - h, p1 + h, p0 + h, 0.5f * (p0 + p1));
      tri(-h, p1 - h, p0 - h, Vec3(0, -1, 0));
      tri(h, p0 + h, p1 + h, Vec3(0, 1, 0));
    }
    cyl_n = static_cast<GLsizei>(v.size() / 6);
    Upload(v, cyl_vao, cyl_vbo, 6, 3);
    // Disc in the x–y plane (shadow), radius 1.
    v.clear();
    for (int i = 0; i < kSides; ++i) {
      const float a0 = 2 * std::numbers::pi_v<float> * i / kSides,
                  a1 = 2 * std::numbers::pi_v<float> * (i + 1) / kSides;
      tri(Vec3::Zero(), Vec3(std::cos(a0), std::sin(a0), 0), Vec3(std::cos(a1), std::sin(a1), 0),
          Vec3::UnitZ());
    }
    disc_n = static_cast<GLsizei>(v.size() / 6);
    Upload(v, disc_vao, disc_vbo, 6, 3);
    gl.GenVertexArrays(1, &hud_vao);
    gl.BindVertexArray(hud_vao);
    gl.GenBuffers(1, &hud_vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, hud_vbo);
    constexpr GLsizei kStride = kHudFloats * sizeof(float);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, kStride, nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, kStride,
                           reinterpret_cast<void*>(3 * sizeof(float)));
    gl.EnableVertexAttribArray(2);
    gl.VertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, kStride,
                           reinterpret_cast<void*>(5 * sizeof(float)));
    UploadRibbon({}, dyn_vao, dyn_vbo);  // per-frame arrows
  }

  // Glyph atlas from FreeType (DejaVu Sans): ASCII and Latin-1, plus the few symbols the HUD uses.
  void CreateFont() {
    FT_Library lib;
    if (FT_Init_FreeType(&lib)) throw GlContextError("renderer: FreeType init failed");
    FT_Face face;
    if (FT_New_Face(lib, kFontPath, 0, &face)) {
      FT_Done_FreeType(lib);
      throw GlContextError(std::string("renderer: cannot load font ") + kFontPath +
                           " (Debian package fonts-dejavu-core)");
    }
    const int px = std::max(12, def.height / 40);
    FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(px));
    line_height = static_cast<float>(face->size->metrics.height >> 6);
    std::vector<unsigned> codes;
    for (unsigned c = 32; c < 127; ++c) codes.push_back(c);
    for (unsigned c = 160; c < 256; ++c) codes.push_back(c);
    for (unsigned c :
         {0x03BBu, 0x03B8u, 0x2248u, 0x2192u, 0x0394u, 0x03C8u, 0x03B4u, 0x03BCu, 0x2265u, 0x221Eu})
      codes.push_back(c);  // λ θ ≈ → Δ ψ δ μ ≥ ∞
    constexpr int kAtlas = 1024;
    std::vector<std::uint8_t> img(kAtlas * kAtlas, 0);
    int pen_x = 1, pen_y = 1, row_h = 0;
    for (unsigned c : codes) {
      if (FT_Load_Char(face, c, FT_LOAD_RENDER)) continue;
      const FT_Bitmap& bm = face->glyph->bitmap;
      const int w = static_cast<int>(bm.width), h = static_cast<int>(bm.rows);
      if (pen_x + w + 1 >= kAtlas) {
        pen_x = 1;
        pen_y += row_h + 1;
        row_h = 0;
      }
      if (pen_y + h + 1 >= kAtlas) break;
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x)
          img[(pen_y + y) * kAtlas + pen_x + x] = bm.buffer[y * bm.pitch + x];
      }
      glyphs[c] = {static_cast<float>(pen_x) / kAtlas,
                   static_cast<float>(pen_y) / kAtlas,
                   static_cast<float>(pen_x + w) / kAtlas,
                   static_cast<float>(pen_y + h) / kAtlas,
                   static_cast<float>(w),
                   static_cast<float>(h),
                   static_cast<float>(face->glyph->bitmap_left),
                   static_cast<float>(face->glyph->bitmap_top),
                   static_cast<float>(face->glyph->advance.x >> 6)};
      pen_x += w + 1;
      row_h = std::max(row_h, h);
    }
    FT_Done_Face(face);
    FT_Done_FreeType(lib);
    gl.GenTextures(1, &atlas);
    gl.BindTexture(GL_TEXTURE_2D, atlas);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, kAtlas, kAtlas, 0, GL_RED, GL_UNSIGNED_BYTE, img.data());
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  }

  // --- drawing ---------------------------------------------------------------------------
  void Mesh(GLuint vao, GLsizei n, const Mat4& model, Color c, bool lit = true, int pattern = 0) {
    const Mat4 mvp = view_proj * model;
    const int index = MeshProgramIndex(pattern, lit);
    if (index != kDefaultMeshProgram) gl.UseProgram(MeshProgram(index));
    const MeshUniforms& m = mu[index];
    gl.UniformMatrix4fv(m.mvp, 1, GL_FALSE, mvp.data());
    gl.UniformMatrix4fv(m.model, 1, GL_FALSE, model.data());
    gl.Uniform4f(m.color, c.r, c.g, c.b, c.a);
    gl.BindVertexArray(vao);
    // An opaque mesh is drawn without blending, the same pixels for less work: llvmpipe would
    // read and mix the destination under every one of them (the road covers the frame).
    const bool opaque = c.a >= 1.0f;
    if (opaque) gl.Disable(GL_BLEND);
    gl.DrawArrays(GL_TRIANGLES, 0, n);
    if (opaque) gl.Enable(GL_BLEND);
    if (index != kDefaultMeshProgram) gl.UseProgram(mesh_prog);
  }
  void Cube(const Mat4& model, Color c, bool lit = true) { Mesh(cube_vao, cube_n, model, c, lit); }
  void Ground(float x0, float x1, float y0, float y1, float z, const Material& mat) {
    Mesh(cube_vao, cube_n, Flat(x0, x1, y0, y1, z), mat.color, false, mat.pattern);
  }

  void Ribbon(GLuint vao, GLsizei n, GLsizei first = 0) {
    if (n <= first) return;
    gl.UseProgram(ribbon_prog);
    gl.UniformMatrix4fv(u.ribbon_mvp, 1, GL_FALSE, view_proj.data());
    gl.BindVertexArray(vao);
    gl.DrawArrays(GL_TRIANGLES, first, n - first);
    gl.UseProgram(mesh_prog);
  }
  void DynamicRibbon(const std::vector<float>& v) {
    if (v.empty()) return;
    gl.BindVertexArray(dyn_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, dyn_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(),
                  GL_STREAM_DRAW);
    Ribbon(dyn_vao, static_cast<GLsizei>(v.size() / 7));
  }

  // Records vertices (x, y, u, v per vertex) in colour c at hud_depth; FlushHud draws them. A
  // line strip is recorded as the GL_LINES pairs of its segments, so strips merge too.
  void HudQuads(const std::vector<float>& v, Color c, bool textured, GLenum mode = GL_TRIANGLES) {
    if (v.size() < 8) return;
    const int t = textured ? 1 : 0;
    const GLenum recorded = mode == GL_LINE_STRIP ? GL_LINES : mode;
    const GLint first = static_cast<GLint>(hud_v.size() / kHudFloats);
    auto push = [&](size_t i) {
      hud_v.insert(hud_v.end(),
                   {v[i], v[i + 1], hud_depth, v[i + 2], v[i + 3], c.r, c.g, c.b, c.a});
    };
    for (size_t i = 0; i + 3 < v.size(); i += 4) {
      if (mode == GL_LINE_STRIP && i > 4) push(i - 4);  // the next segment starts where one ended
      push(i);
    }
    const GLsizei count = static_cast<GLsizei>(hud_v.size() / kHudFloats) - first;
    if (!hud_draws.empty()) {
      HudDraw& last = hud_draws.back();
      if (last.textured == t && last.mode == recorded && last.line_width == hud_line_width &&
          last.first + last.count == first) {
        last.count += count;
        return;
      }
    }
    hud_draws.push_back({t, recorded, hud_line_width, first, count});
  }

  // Draws what the HUD recorded since BeginHud, in order, and starts a new recording.
  void FlushHud() {
    if (!hud_draws.empty()) {
      gl.BindVertexArray(hud_vao);
      gl.BindBuffer(GL_ARRAY_BUFFER, hud_vbo);
      gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(hud_v.size() * sizeof(float)),
                    hud_v.data(), GL_STREAM_DRAW);
      int program = -1;
      for (const HudDraw& d : hud_draws) {
        if (d.textured != program) gl.UseProgram(hud_progs[d.textured]);
        program = d.textured;
        if (d.mode == GL_LINES) gl.LineWidth(d.line_width);
        gl.DrawArrays(d.mode, d.first, d.count);
      }
      gl.LineWidth(1.0f);
    }
    hud_v.clear();
    hud_draws.clear();
  }

  // The HUD programs over a w × h pixel area (y down), in front of everything.
  void BeginHud(float w, float h) {
    const Mat4 proj = Ortho(0, w, h, 0);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, atlas);
    for (int t = 0; t < 2; ++t) {
      gl.UseProgram(hud_progs[t]);
      gl.UniformMatrix4fv(hu[t].proj, 1, GL_FALSE, proj.data());
      if (t == 1) gl.Uniform1i(hu[t].atlas, 0);
    }
    hud_depth = -1.0f;
    hud_v.clear();
    hud_draws.clear();
  }

  // A HUD panel's background (kPanelColor), also remembered for the depth mask.
  void Panel(float x, float y, float w, float h) {
    Rect(x, y, w, h, kPanelColor);
    hud_panels.push_back({x, y, w, h});
  }

  void Rect(float x, float y, float w, float h, Color c) {
    HudQuads({x, y, 0, 0, x + w, y,     0, 0, x + w, y + h, 0, 0,
              x, y, 0, 0, x + w, y + h, 0, 0, x,     y + h, 0, 0},
             c, false);
  }

  // UTF-8 text with its baseline at (x, y), y down from the top of the image.
  float Text(const std::string& s, float x, float y, Color c) {
    std::vector<float> v;
    for (size_t i = 0; i < s.size();) {
      unsigned cp = static_cast<unsigned char>(s[i]);
      int len = 1;
      if (cp >= 0xF0)
        cp &= 0x07, len = 4;
      else if (cp >= 0xE0)
        cp &= 0x0F, len = 3;
      else if (cp >= 0xC0)
        cp &= 0x1F, len = 2;
      for (int k = 1; k < len && i + k < s.size(); ++k)
        cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
      i += len;
      const auto it = glyphs.find(cp);
      if (it == glyphs.end()) continue;
      const Glyph& g = it->second;
      const float x0 = x + g.left, y0 = y - g.top, x1 = x0 + g.w, y1 = y0 + g.h;
      v.insert(v.end(), {x0, y0, g.u0, g.v0, x1, y0, g.u1, g.v0, x1, y1, g.u1, g.v1,
                         x0, y0, g.u0, g.v0, x1, y1, g.u1, g.v1, x0, y1, g.u0, g.v1});
      x += g.advance;
    }
    HudQuads(v, c, true);
    return x;
  }

  float TextWidth(const std::string& s) {
    float w = 0;
    for (size_t i = 0; i < s.size();) {
      unsigned cp = static_cast<unsigned char>(s[i]);
      int len = cp >= 0xF0 ? 4 : cp >= 0xE0 ? 3 : cp >= 0xC0 ? 2 : 1;
      cp &= len == 4 ? 0x07 : len == 3 ? 0x0F : len == 2 ? 0x1F : 0xFF;
      for (int k = 1; k < len && i + k < s.size(); ++k)
        cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
      i += len;
      const auto it = glyphs.find(cp);
      if (it != glyphs.end()) w += it->second.advance;
    }
    return w;
  }

  void StripChart(float x, float y, float w, float h,
                  const std::vector<std::pair<double, double>>& pts, double t0, double t1,
                  double lo, double hi, Color c) {
    std::vector<float> v;
    for (const auto& [t, val] : pts) {
      const float px = x + static_cast<float>((t - t0) / (t1 - t0)) * w;
      const float py = y + h - static_cast<float>((std::clamp(val, lo, hi) - lo) / (hi - lo)) * h;
      v.insert(v.end(), {px, py, 0, 0});
    }
    HudQuads(v, c, false, GL_LINE_STRIP);
  }

  struct Series {
    std::vector<std::pair<double, double>> pts;
    Color color;
    bool dashed = false;
  };
  struct Axis {
    double lo, hi;
    int ticks;        // intervals
    const char* fmt;  // tick label format
    bool plus_top;    // the top label reads "0.3+": values above are pinned there
  };
  // One chart: a panel, its title (with optional coloured legend words), gridlines and tick
  // values, the time span, and the series (2 px; dashed ones 1 px, 40 ms on, 40 ms off).
  void Chart(float cx0, float cy, float cw, float ch, const std::string& title,
             const std::vector<std::pair<std::string, Color>>& legend, const Axis& axis, double t0,
             double t1, const std::vector<Series>& series) {
    const float lh = line_height, pad = lh * 0.6f;
    const Color white{1, 1, 1, 1}, grid{0.55f, 0.6f, 0.65f, 0.45f}, tick{0.75f, 0.8f, 0.85f, 1};
    Panel(cx0, cy, cw, ch + 2.8f * lh);
    float tx = Text(title, cx0 + pad, cy + lh, white);
    for (const auto& [word, c] : legend) tx = Text(word, tx + 0.4f * lh, cy + lh, c);
    const float label_w = 3.2f * lh;  // room for the tick values on the left
    const float px0 = cx0 + pad + label_w, pw = cw - 2 * pad - label_w;
    const float py = cy + 1.9f * lh, phh = ch - 0.2f * lh;
    std::vector<float> grid_v;  // every gridline in one GL_LINES draw
    for (int k = 0; k <= axis.ticks; ++k) {
      const float gy = py + phh - static_cast<float>(k) / axis.ticks * phh;
      grid_v.insert(grid_v.end(), {px0, gy, 0, 0, px0 + pw, gy, 0, 0});
    }
    HudQuads(grid_v, grid, false, GL_LINES);
    for (int k = 0; k <= axis.ticks; ++k) {
      const double value = axis.lo + (axis.hi - axis.lo) * k / axis.ticks;
      char label[32];
      std::snprintf(label, sizeof label, axis.fmt, value);
      std::string s = label;
      if (s == "-0") s = "0";
      if (axis.plus_top && k == axis.ticks) s += "+";
      const float yy = py + phh - static_cast<float>(k) / axis.ticks * phh + 0.35f * lh;
      Text(s, cx0 + pad, yy, tick);
    }
    char tl[32], tr[32];
    std::snprintf(tl, sizeof tl, "%.1f s", t0);
    std::snprintf(tr, sizeof tr, "%.1f s", t1);
    Text(tl, px0, py + phh + 1.05f * lh, tick);
    Text(tr, px0 + pw - 2.6f * lh, py + phh + 1.05f * lh, tick);
    for (const Series& s : series) {
      if (!s.dashed) {
        hud_line_width = 2.0f;  // the data lines stand out from the 1-pixel grid
        StripChart(px0, py, pw, phh, s.pts, t0, t1, axis.lo, axis.hi, s.color);
        hud_line_width = 1.0f;
        continue;
      }
      // Dashes as GL_LINES pairs (one draw): a segment wherever both ends are "on".
      std::vector<float> dash_v;
      auto on = [](double t) { return static_cast<long>(std::floor(t / 0.04)) % 2 == 0; };
      auto px = [&](const std::pair<double, double>& q) {
        return std::array<float, 2>{
            px0 + static_cast<float>((q.first - t0) / (t1 - t0)) * pw,
            py + phh -
                static_cast<float>((std::clamp(q.second, axis.lo, axis.hi) - axis.lo) /
                                   (axis.hi - axis.lo)) *
                    phh};
      };
      for (size_t i = 1; i < s.pts.size(); ++i) {
        if (!on(s.pts[i - 1].first) || !on(s.pts[i].first)) continue;
        const auto p0 = px(s.pts[i - 1]), p1 = px(s.pts[i]);
        dash_v.insert(dash_v.end(), {p0[0], p0[1], 0, 0, p1[0], p1[1], 0, 0});
      }
      HudQuads(dash_v, s.color, false, GL_LINES);
    }
  }

  // The last trace row at or before t (the first row before the trace starts).
  size_t CarRowAt(size_t lane, double t_s) const {
    const TraceTable& tb = *lanes[lane].trace;
    const size_t tc = cars[lane]->cols.t;
    size_t lo = 0, hi = tb.rows();  // first row with t > t_s, by bisection
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      if (tb.at(mid, tc) <= t_s) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    return lo == 0 ? 0 : lo - 1;
  }

  // The first row at which the car's x reaches x_m (x only grows while the car moves forward;
  // the bisection needs no more than that).
  size_t CarRowAtX(size_t lane, double x_m) const {
    const TraceTable& tb = *lanes[lane].trace;
    const size_t xc = cars[lane]->cols.x;
    size_t lo = 0, hi = tb.rows();
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      if (tb.at(mid, xc) < x_m) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    return std::min(lo, tb.rows() - 1);
  }

  // A column of a car lane over [t0, t1], at most ~300 points (the chart is ~380 px wide).
  std::vector<std::pair<double, double>> CarSeries(size_t lane, size_t column, double t0,
                                                   double t1) const {
    const TraceTable& tb = *lanes[lane].trace;
    const size_t tc = cars[lane]->cols.t;
    const size_t i0 = CarRowAt(lane, t0), i1 = CarRowAt(lane, t1);
    const size_t stride = std::max<size_t>(1, (i1 - i0) / 300);
    std::vector<std::pair<double, double>> pts;
    for (size_t i = i0; i <= i1; i += stride) {
      if (tb.at(i, tc) >= t0) pts.push_back({tb.at(i, tc), tb.at(i, column)});
    }
    if (i1 > i0) pts.push_back({tb.at(i1, tc), tb.at(i1, column)});
    return pts;
  }

  void DrawCar(const CarLane& c, const CarFrame& f, Color body, bool xray, const View& v) {
    const float h = static_cast<float>(c.cg_height_m), r = static_cast<float>(c.radius_m);
    const float x = static_cast<float>(f.x_m), y = static_cast<float>(f.y_m);
    const float yaw = static_cast<float>(f.yaw_rad);
    // Body attitude as the Bullet car reports it (vehicle/car_state.h): R = Rz(ψ) Ry(θ) Rx(φ),
    // θ > 0 nose down, φ > 0 right side down, about the CG at its height at rest.
    const Eigen::Affine3f b = Eigen::Translation3f(x, y, h) *
                              Eigen::AngleAxisf(yaw, Vec3::UnitZ()) *
                              Eigen::AngleAxisf(static_cast<float>(f.pitch_rad), Vec3::UnitY()) *
                              Eigen::AngleAxisf(static_cast<float>(f.roll_rad), Vec3::UnitX());
    const Mat4 bm = b.matrix();
    Mesh(c.paint_vao, c.paint_n, bm, body);
    Mesh(c.glass_vao, c.glass_n, bm, {0.20f, 0.27f, 0.35f});
    Cube(bm * Box(Vec3(0.5f * (c.roof_front + c.roof_rear), 0, c.zr - h + 0.015f),
                  Vec3(c.roof_front - c.roof_rear + 0.06f, 2 * c.roof_hw + 0.02f, 0.03f)),
         body);
    const Color bumper{0.12f, 0.12f, 0.13f};
    Cube(bm * Box(Vec3(c.front + 0.03f, 0, c.zs - h + 0.1f), Vec3(0.08f, 2 * c.hw - 0.08f, 0.16f)),
         bumper);
    Cube(bm * Box(Vec3(c.rear - 0.03f, 0, c.zs - h + 0.1f), Vec3(0.08f, 2 * c.hw - 0.08f, 0.16f)),
         bumper);
    for (float s : {-1.0f, 1.0f}) {
      Cube(bm * Box(Vec3(c.front + 0.01f, s * (c.hw - 0.22f), c.zs + 0.25f - h),
                    Vec3(0.04f, 0.30f, 0.09f)),
           {1.0f, 0.95f, 0.75f}, false);
      Cube(bm * Box(Vec3(c.rear - 0.01f, s * (c.hw - 0.2f), c.zb - 0.16f - h),
                    Vec3(0.04f, 0.28f, 0.10f)),
           {0.85f, 0.05f, 0.05f}, false);
    }
    if (xray) {
      // From straight above the body hides the wheels; the top view shows them over it, so
      // steering and lock read at a glance.
      gl.Enable(GL_SCISSOR_TEST);
      gl.Scissor(v.x, v.y, v.w, v.h);
      gl.Clear(GL_DEPTH_BUFFER_BIT);
      gl.Disable(GL_SCISSOR_TEST);
    }
    const float cs = std::cos(yaw), sn = std::sin(yaw);
    for (int w = 0; w < kCarWheels; ++w) {
      const float hx = static_cast<float>(c.mp.hub_x_m[w]),
                  hy = static_cast<float>(c.mp.hub_y_m[w]);
      const Vec3 hub(x + cs * hx - sn * hy, y + sn * hx + cs * hy, r);
      const float heading = yaw + (IsFrontWheel(w) ? static_cast<float>(f.steer_rad) : 0.0f);
      const float spin = static_cast<float>(f.wheels[w].spin_angle_rad);
      const float side = IsLeftWheel(w) ? 1.0f : -1.0f;
      // Positive ω rolls forward: a rotation about the wheel's +y (the top moves forward).
      const Eigen::Affine3f wf =
          Eigen::Translation3f(hub) * Eigen::AngleAxisf(heading, Vec3::UnitZ());
      const Eigen::AngleAxisf turn(spin, Vec3::UnitY());
      Mesh(cyl_vao, cyl_n, (wf * turn * Eigen::Scaling(r, 0.2f, r)).matrix(),
           {0.06f, 0.06f, 0.06f});
      Mesh(cyl_vao, cyl_n,
           (wf * Eigen::Translation3f(0, side * 0.101f, 0) * turn *
            Eigen::Scaling(0.64f * r, 0.01f, 0.64f * r))
               .matrix(),
           {0.72f, 0.72f, 0.75f});
      for (int s = 0; s < 5; ++s) {
        const Eigen::AngleAxisf spoke(spin + 2 * kPi * s / 5, Vec3::UnitY());
        Cube((wf * Eigen::Translation3f(0, side * 0.108f, 0) * spoke *
              Eigen::Translation3f(0.3f * r, 0, 0) * Eigen::Scaling(0.58f * r, 0.012f, 0.08f * r))
                 .matrix(),
             s == 0 ? Color{0.9f, 0.12f, 0.08f} : Color{0.25f, 0.25f, 0.28f});
      }
      // The spin marker on the tread, seen from any side (and from above).
      Cube((wf * turn * Eigen::Translation3f(0, 0, r) * Eigen::Scaling(0.09f, 0.205f, 0.025f))
               .matrix(),
           {0.95f, 0.15f, 0.1f}, false);
    }
  }

  // Force arrows at the contact patches in the wheel's frame: Fx along the wheel's heading
  // (braking-positive in the trace, so a braking force points backwards), Fy along its left.
  void DrawForces(const CarLane& c, const CarFrame& f) {
    std::vector<float> v;
    const double cs = std::cos(f.yaw_rad), sn = std::sin(f.yaw_rad);
    for (int w = 0; w < kCarWheels; ++w) {
      const double hx = c.mp.hub_x_m[w], hy = c.mp.hub_y_m[w];
      const float px = static_cast<float>(f.x_m + cs * hx - sn * hy),
                  py = static_cast<float>(f.y_m + sn * hx + cs * hy);
      const double hd = f.yaw_rad + (IsFrontWheel(w) ? f.steer_rad : 0.0);
      const float ux = static_cast<float>(std::cos(hd)), uy = static_cast<float>(std::sin(hd));
      const float fx = static_cast<float>(-f.wheels[w].fx_n) * kForceScale_mpn,
                  fy = static_cast<float>(f.wheels[w].fy_n) * kForceScale_mpn;
      PushArrow(v, px, py, fx * ux, fx * uy, 0.05f, kFxColor);
      PushArrow(v, px, py, -fy * uy, fy * ux, 0.06f, kFyColor);
    }
    DynamicRibbon(v);
  }

  // One view: the world around `ids`' vehicles from the camera, then its depth-tested labels.
  void DrawView(const View& v, const std::vector<size_t>& ids, double t_s,
                const std::vector<LaneFrame>& qf, const std::vector<CarFrame>& cf) {
    gl.Viewport(v.x, v.y, v.w, v.h);
    const float aspect = static_cast<float>(v.w) / static_cast<float>(v.h);
    const size_t nq = ids.size();
    float cx = 0, cy = 0, lanes_y = 0, road_y0, road_y1;
    if (car_scene) {
      cx = static_cast<float>(cf[ids[0]].x_m);
      cy = static_cast<float>(cf[ids[0]].y_m);
      road_y0 = -kCarStripHalf_m;
      road_y1 = kCarStripHalf_m;
    } else {
      for (size_t k : ids) cx = std::max(cx, static_cast<float>(qf[k].row.x_m));
      lanes_y = static_cast<float>((nq - 1) * kLaneSpacing_m);
      cy = 0.5f * lanes_y;
      const float road_w = static_cast<float>(nq * kLaneSpacing_m) + 1.0f;
      road_y0 = cy - 0.5f * road_w;
      road_y1 = cy + 0.5f * road_w;
    }
    // Drawn x range: 30 m behind the vehicle (side and chase look ahead), 80 m when orbiting.
    float x_lo = cx - (def.camera == CameraMode::kOrbit ? 80.0f : 30.0f), x_hi = cx + 120.0f;
    Mat4 proj = Perspective(0.75f, aspect, 0.3f, 400.0f), view;
    const bool top = def.camera == CameraMode::kTop;
    switch (def.camera) {
      case CameraMode::kSide:
        view = car_scene ? LookAt(Vec3(cx, cy - 9.5f, 2.6f), Vec3(cx, cy, 0.6f), Vec3::UnitZ())
                         : LookAt(Vec3(cx, -7.0f - 1.2f * lanes_y, 2.2f + 1.1f * lanes_y),
                                  Vec3(cx, cy, 0.6f), Vec3::UnitZ());
        break;
      case CameraMode::kChase:  // along the road, not the heading: a spinning car stays readable
        view = car_scene
                   ? LookAt(Vec3(cx - 10.0f, cy, 3.4f), Vec3(cx + 5.0f, cy, 0.5f), Vec3::UnitZ())
                   : LookAt(Vec3(cx - 9.0f, -3.0f, 3.0f), Vec3(cx + 4.0f, cy, 0.4f), Vec3::UnitZ());
        break;
      case CameraMode::kFixed:
        view = LookAt(Vec3(10.0f, -25.0f - lanes_y, 8.0f), Vec3(14.0f, cy, 0.0f), Vec3::UnitZ());
        x_lo = -80.0f;
        x_hi = std::max(x_hi, 120.0f);
        break;
      case CameraMode::kOrbit: {
        const float phi = -0.5f * kPi + 0.4f * static_cast<float>(t_s), rad = 10.0f + lanes_y;
        view =
            LookAt(Vec3(cx + rad * std::cos(phi), cy + rad * std::sin(phi), 3.5f + 0.5f * lanes_y),
                   Vec3(cx, cy, 0.6f), Vec3::UnitZ());
        break;
      }
      case CameraMode::kTop: {
        // Straight down, orthographic (distances read true), x to the right, the driver's left
        // up; the road's centre line fixed in the frame, so lateral drift shows against it.
        const float hh = std::max(0.5f * (road_y1 - road_y0) + 0.5f, 20.0f / aspect),
                    hw = hh * aspect;
        const float X = cx + 0.2f * hw, Y = car_scene ? 0.0f : cy;
        view = LookAt(Vec3(X, Y, 60.0f), Vec3(X, Y, 0.0f), Vec3::UnitY());
        proj = Ortho(-hw, hw, -hh, hh, 1.0f, 120.0f);
        x_lo = X - hw - 2.0f;
        x_hi = X + hw + 2.0f;
        break;
      }
    }
    view_proj = proj * view;
    for (size_t k : ids) {
      lane_view_proj[k] = view_proj;
      lane_view[k] = v;
    }
    gl.UseProgram(mesh_prog);

    // Ground layers, topmost first with depth writes, so each road pixel is shaded once (llvmpipe
    // skips the shader where the early depth test fails): patches (later ones on top, a
    // fraction of a millimetre higher), segments 2 mm below, grass 2 cm below. Then the
    // markings on top (4 mm up, polygon offset, no depth writes, painter's order): μ-jump
    // lines, lane lines, marker lines, shadows, skid marks, the path.
    if (car_scene) {
      for (size_t j = def.patches.size(); j-- > 0;) {
        const RoadPatchStripe& p = def.patches[j];
        const float a = std::max(static_cast<float>(std::max<double>(p.x_min_m, -1e6)), x_lo),
                    b = std::min(static_cast<float>(std::min<double>(p.x_max_m, 1e6)), x_hi),
                    c0 = std::max(static_cast<float>(std::max<double>(p.y_min_m, -1e6)), road_y0),
                    c1 = std::min(static_cast<float>(std::min<double>(p.y_max_m, 1e6)), road_y1);
        if (b > a && c1 > c0)
          Ground(a, b, c0, c1, 0.0005f * static_cast<float>(j), SurfaceMaterial(p.label));
      }
    }
    for (size_t i = 0; i < def.road.size() && !patches_cover_strip; ++i) {
      const float s = i == 0 ? x_lo : static_cast<float>(def.road[i].start_m);
      const float e = i + 1 < def.road.size() ? static_cast<float>(def.road[i + 1].start_m) : x_hi;
      const float a = std::max(s, x_lo), b = std::min(e, x_hi);
      if (b > a) Ground(a, b, road_y0, road_y1, -0.002f, SurfaceMaterial(def.road[i].label));
    }
    // Grass beside the road only (early depth rejection still costs llvmpipe a pass per pixel),
    // reaching 0.5 m under the road's edges: the road lies 1.8 cm above it, and a grass edge at
    // the road's edge left the sky showing through a pixel-high gap in the side view.
    const Color grass{0.36f, 0.55f, 0.30f};
    Mesh(cube_vao, cube_n, Flat(cx - 400, cx + 400, road_y1 - 0.5f, cy + 400, -0.02f), grass,
         false);
    Mesh(cube_vao, cube_n, Flat(cx - 400, cx + 400, cy - 400, road_y0 + 0.5f, -0.02f), grass,
         false);
    gl.DepthMask(GL_FALSE);
    gl.DepthFunc(GL_LEQUAL);
    gl.Enable(GL_POLYGON_OFFSET_FILL);
    gl.PolygonOffset(-1.0f, -4.0f);
    // All flat markings in one draw (llvmpipe pays per draw call).
    std::vector<float> marks;
    const Color paint{0.95f, 0.95f, 0.9f}, jump{1.0f, 0.85f, 0.1f};
    for (size_t i = 1; i < def.road.size();
         ++i) {  // μ-jumps: a yellow line where the surface changes
      const float s = static_cast<float>(def.road[i].start_m);
      if (s > x_lo && s < x_hi) Mark(marks, s - 0.06f, s + 0.06f, road_y0, road_y1, jump);
    }
    if (car_scene) {
      for (float y : {-kCarEdge_m, kCarEdge_m})
        Mark(marks, x_lo, x_hi, y - 0.06f, y + 0.06f, paint);
      for (float y : {-kCarLaneHalf_m, kCarLaneHalf_m}) {
        for (float x = std::floor(x_lo / 6) * 6; x < x_hi; x += 6)
          Mark(marks, x, x + 3.0f, y - 0.05f, y + 0.05f, paint);
      }
    } else {
      for (float y : {road_y0 + 0.15f, road_y1 - 0.15f})
        Mark(marks, x_lo, x_hi, y - 0.06f, y + 0.06f, paint);
      for (size_t k = 1; k < nq; ++k) {
        const float y = static_cast<float>((k - 0.5) * kLaneSpacing_m);
        for (float x = std::floor(x_lo / 6) * 6; x < x_hi; x += 6)
          Mark(marks, x, x + 3.0f, y - 0.05f, y + 0.05f, paint);
      }
    }
    // Distance markers every 5 m: a line across the road, a post on the far (left) verge, taller
    // every 10 m, and its label (depth-tested below).
    std::vector<std::pair<Vec3, int>> marker_labels;
    const float post_y = road_y1 + 0.4f;
    if (def.markers) {
      for (int x = static_cast<int>(std::ceil(std::max(x_lo, 0.0f) / 5)) * 5; x < x_hi; x += 5) {
        const float fx = static_cast<float>(x);
        Mark(marks, fx - 0.03f, fx + 0.03f, road_y0 + 0.3f, road_y1 - 0.3f,
             {0.85f, 0.85f, 0.8f, 0.5f});
        const float hgt = x % 10 == 0 ? 0.8f : 0.5f;
        // Labelled within 35 m ahead of the vehicle (farther ones crowd the horizon); in the
        // top view on the road's left edge, inside the frame.
        if (fx < cx + 35.0f || top || def.camera == CameraMode::kFixed) {
          marker_labels.push_back(
              {top ? Vec3(fx + 0.3f, road_y1 - 0.3f, 0.01f) : Vec3(fx, post_y, hgt + 0.15f), x});
        }
      }
    }
    DynamicRibbon(marks);
    for (size_t k : ids) {
      if (car_scene) {
        const CarLane& c = *cars[k];
        const CarFrame& f = cf[k];
        const Eigen::Affine3f sh =
            Eigen::Translation3f(static_cast<float>(f.x_m), static_cast<float>(f.y_m), kMarkZ) *
            Eigen::AngleAxisf(static_cast<float>(f.yaw_rad), Vec3::UnitZ()) *
            Eigen::Translation3f(0.5f * (c.front + c.rear), 0, 0) *
            Eigen::Scaling(0.5f * (c.front - c.rear) + 0.1f, c.hw + 0.15f, 1.0f);
        Mesh(disc_vao, disc_n, sh.matrix(), {0, 0, 0, 0.35f}, false);
        const size_t row = CarRowAt(k, t_s);
        // Only what was laid down since the car passed the drawn range's start (x_lo, less 5 m
        // for the car's length): a locked car leaves ~14 000 skid triangles over 136 m, and
        // llvmpipe shades every vertex it is given, visible or not.
        const size_t from = CarRowAtX(k, x_lo - 5.0);
        const GLsizei skid0 = from == 0 ? 0 : c.skid_upto[from - 1];
        const GLsizei path0 = from == 0 ? 0 : c.path_upto[from - 1];
        Ribbon(c.skid_vao, c.skid_upto[row], std::min(skid0, c.skid_upto[row]));
        if (top) Ribbon(c.path_vao, c.path_upto[row], std::min(path0, c.path_upto[row]));
        continue;
      }
      const LaneFrame& f = qf[k];
      const float y = static_cast<float>(k * kLaneSpacing_m);
      const float x = static_cast<float>(f.row.x_m);
      for (const auto& [s, e] : skids[k]) {
        const float a = static_cast<float>(s), b = std::min(static_cast<float>(e), x);
        if (b > a)
          Cube(Flat(a, b, y - 0.79f, y - 0.41f, kMarkZ), {0.05f, 0.05f, 0.05f, 0.85f}, false);
      }
      Mesh(disc_vao, disc_n, Box(Vec3(x, y, kMarkZ), Vec3(1.6f, 1.0f, 1.0f)), {0, 0, 0, 0.35f},
           false);
    }
    gl.Disable(GL_POLYGON_OFFSET_FILL);
    gl.DepthFunc(GL_LESS);
    gl.DepthMask(GL_TRUE);
    if (def.markers) {
      for (int x = static_cast<int>(std::ceil(std::max(x_lo, 0.0f) / 5)) * 5; x < x_hi; x += 5) {
        const float hgt = x % 10 == 0 ? 0.8f : 0.5f;
        Cube(Box(Vec3(static_cast<float>(x), post_y, hgt / 2), Vec3(0.08f, 0.08f, hgt)),
             {0.97f, 0.97f, 0.97f});
      }
    }

    // Vehicles.
    std::vector<std::pair<Vec3, size_t>> lane_labels;
    for (size_t k : ids) {
      const Color body = kLaneColors[k % std::size(kLaneColors)];
      if (car_scene) {
        DrawCar(*cars[k], cf[k], body, top, v);
        continue;
      }
      const LaneFrame& f = qf[k];
      const float y = static_cast<float>(k * kLaneSpacing_m);
      const float r = static_cast<float>(lanes[k].wheel_radius_m);
      const float x = static_cast<float>(f.row.x_m);
      lane_labels.push_back({Vec3(x, y, r + 1.6f), k});
      Cube(Box(Vec3(x, y, r + 0.55f), Vec3(2.2f, 1.0f, 0.55f)), body);
      Cube(Box(Vec3(x - 0.2f, y, r + 1.0f), Vec3(1.1f, 0.9f, 0.4f)), {0.75f, 0.85f, 0.95f});
      // Wheel on the near side. Positive ω rolls forward: rotation about +y.
      const float ang = static_cast<float>(f.wheel_angle_rad);
      const Vec3 hub(x, y - 0.62f, r);
      Mesh(cyl_vao, cyl_n, Box(hub, Vec3(r, 0.24f, r)), {0.08f, 0.08f, 0.08f});
      Mesh(cyl_vao, cyl_n, Box(hub + Vec3(0, -0.121f, 0), Vec3(0.68f * r, 0.01f, 0.68f * r)),
           {0.72f, 0.72f, 0.75f});
      for (int s = 0; s < 5; ++s) {
        const float a = ang + 2 * kPi * s / 5;
        const Vec3 c = hub + Vec3(0.34f * r * std::cos(a), -0.13f, -0.34f * r * std::sin(a));
        Cube(Box(c, Vec3(0.62f * r, 0.015f, 0.07f * r), a),
             s == 0 ? Color{0.85f, 0.15f, 0.1f} : Color{0.25f, 0.25f, 0.28f});
      }
    }
    if (car_scene && def.forces) {
      gl.Disable(GL_DEPTH_TEST);  // an overlay: drawn over the body, as the wheels in `top`
      for (size_t k : ids) DrawForces(*cars[k], cf[k]);
      gl.Enable(GL_DEPTH_TEST);
    }

    // Labels in this view's pixels. Marker labels sit at their anchor's depth, so the car in
    // front hides them (depth test, no depth writes); the rest are drawn in front.
    BeginHud(static_cast<float>(v.w), static_cast<float>(v.h));
    gl.DepthMask(GL_FALSE);
    auto to_px = [&](const Vec3& p, float& sx, float& sy, float& depth) {
      const Vec4 c = view_proj * Vec4(p.x(), p.y(), p.z(), 1.0f);
      if (c.w() <= 0) return false;
      sx = (c.x() / c.w() * 0.5f + 0.5f) * v.w;
      sy = (0.5f - c.y() / c.w() * 0.5f) * v.h;
      depth = c.z() / c.w();
      return true;
    };
    float sx, sy, depth;
    for (const auto& [p, metres] : marker_labels) {
      if (!to_px(p, sx, sy, depth) || sx < 0 || sx > v.w) continue;
      hud_depth = depth;
      Text(std::to_string(metres) + " m", sx - 12, sy, {0.1f, 0.1f, 0.1f, 1});
    }
    hud_depth = -1.0f;
    if (!car_scene) {
      // Surface labels at the start of each visible road segment, on the far verge.
      for (const RoadStripe& seg : def.road) {
        const float sx0 = std::max(static_cast<float>(seg.start_m), cx - 8.0f);  // ~ the left edge
        if (sx0 > x_hi) continue;
        if (!to_px(Vec3(sx0 + 0.5f, road_y1 - 0.6f, 0.0f), sx, sy, depth)) continue;
        if (sx > -200 && sx < v.w) Text(seg.label, std::max(sx, 4.0f), sy, {1.0f, 0.95f, 0.55f, 1});
      }
      for (const auto& [p, k] : lane_labels) {
        if (!to_px(p, sx, sy, depth)) continue;
        const std::string& label = lanes[k].label;
        Rect(sx - 0.3f * line_height * label.size() - 4, sy - line_height,
             0.6f * line_height * label.size() + 8, 1.2f * line_height,
             {0.05f, 0.07f, 0.10f, 0.6f});
        Text(label, sx - 0.3f * line_height * label.size(), sy,
             kLaneColors[k % std::size(kLaneColors)]);
      }
    } else {
      // The lane's name at the top centre of its view.
      const std::string& label = lanes[ids[0]].label;
      const float w = TextWidth(label), x0 = 0.5f * (v.w - w);
      Rect(x0 - 6, 0.3f * line_height, w + 12, 1.3f * line_height, {0.05f, 0.07f, 0.10f, 0.7f});
      Text(label, x0, 1.3f * line_height, kLaneColors[ids[0] % std::size(kLaneColors)]);
    }
    FlushHud();
    gl.DepthMask(GL_TRUE);
  }

  // The surface legend: each segment and patch, a swatch in its colour and where it lies.
  std::vector<std::pair<std::string, Color>> Legend() const {
    std::vector<std::pair<std::string, Color>> out;
    for (size_t i = 0; i < def.road.size(); ++i) {
      std::string where = def.road.size() == 1 ? "" : "  x ≥ " + Metres(def.road[i].start_m);
      if (i > 0) where += " (μ-jump)";
      out.push_back({def.road[i].label + where, SurfaceMaterial(def.road[i].label).color});
    }
    constexpr double kInf = std::numeric_limits<double>::infinity();
    auto bound = [](double v) {
      return std::isinf(v) ? std::string(v < 0 ? "-∞" : "∞") : Metres(v);
    };
    for (const RoadPatchStripe& p : def.patches) {
      std::string where;
      const bool all_x = p.x_min_m == -kInf && p.x_max_m == kInf;
      if (all_x && p.y_min_m == 0 && p.y_max_m == kInf) {
        where = "left half (y ≥ 0)";
      } else if (all_x && p.y_min_m == -kInf && p.y_max_m == 0) {
        where = "right half (y < 0)";
      } else {
        where = "x " + bound(p.x_min_m) + " to " + bound(p.x_max_m) + ", y " + bound(p.y_min_m) +
                " to " + bound(p.y_max_m);
      }
      out.push_back({p.label + ": " + where, SurfaceMaterial(p.label).color});
    }
    return out;
  }

  // The text panel (top left, `width_fraction` of the image wide, room for three lines per
  // lane) and its first line, the scene and the time.
  struct TextPanel {
    float w, h;
    float first_lane_y;  // the first lane's baseline
  };
  TextPanel DrawTextPanel(double t_s, float width_fraction) {
    const float lh = line_height, pad = lh * 0.6f;
    TextPanel p{def.width * width_fraction, lh * (1.6f + 4.0f * lanes.size()) + pad, 0};
    Panel(pad, pad, p.w, p.h);
    float ty = pad + lh * 1.1f;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s   t = %.2f s", def.title.c_str(), t_s);
    Text(buf, 2 * pad, ty, {1, 1, 1, 1});
    ty += lh * 1.5f;
    p.first_lane_y = ty;
    return p;
  }

  void DrawQuarterHud(double t_s, const std::vector<LaneFrame>& frames) {
    const float lh = line_height, pad = lh * 0.6f;
    const Color white{1, 1, 1, 1}, dim{0.85f, 0.9f, 0.95f, 1};
    float ty = DrawTextPanel(t_s, 0.34f).first_lane_y;
    char buf[256];
    for (size_t k = 0; k < lanes.size(); ++k) {
      const TraceRow& r = frames[k].row;
      const Color c = kLaneColors[k % std::size(kLaneColors)];
      Rect(2 * pad, ty - lh * 0.7f, lh * 0.7f, lh * 0.7f, c);
      Text(lanes[k].label + (frames[k].stopped ? "   stopped" : ""), 2 * pad + lh, ty, white);
      ty += lh;
      std::snprintf(buf, sizeof buf, "%.1f km/h (%.2f m/s)   distance %.2f m", r.v_mps * 3.6,
                    r.v_mps, r.x_m);
      Text(buf, 2 * pad, ty, dim);
      ty += lh;
      std::snprintf(buf, sizeof buf, "slip λ %.3f (λd %.3f)   brake %.0f N·m", r.slip, r.slip_ref,
                    r.brake_torque_nm);
      Text(buf, 2 * pad, ty, dim);
      ty += lh * 1.6f;
    }
    // Strip charts: slip (with its reference) and brake torque over the last 3 s, on fixed
    // axes with gridlines and tick values, so a viewer reads numbers, not just shapes. Slip is
    // drawn on [0, 0.3] (an ABS band; a locking wheel pins the line at the top, labelled 0.3+);
    // torque on [0, NiceCeiling of the runs' peak].
    const float cw = def.width * 0.30f, ch = def.height * 0.16f, cx0 = def.width - cw - pad;
    const double t1 = std::max(t_s, 3.0), t0 = t1 - 3.0;
    for (int chart = 0; chart < 2; ++chart) {
      std::vector<Series> series;
      for (size_t k = 0; k < lanes.size(); ++k) {
        Series s{{}, kLaneColors[k % std::size(kLaneColors)]}, ref{{}, white, true};
        for (const TraceRow& r : quarter_rows[k]) {
          if (r.t_s < t0 || r.t_s > t_s) continue;
          s.pts.push_back({r.t_s, chart == 0 ? r.slip : r.brake_torque_nm});
          if (chart == 0 && k == 0) ref.pts.push_back({r.t_s, r.slip_ref});
        }
        series.push_back(std::move(s));
        if (!ref.pts.empty()) series.push_back(std::move(ref));
      }
      Chart(cx0, pad + chart * (ch + 3.6f * lh), cw, ch,
            chart == 0 ? "slip λ (dashed: λd)" : "brake torque [N·m]", {},
            chart == 0 ? Axis{0.0, 0.3, 3, "%.1f", true}
                       : Axis{0.0, torque_axis_nm, 3, "%.0f", false},
            t0, t1, series);
    }
  }

  void DrawCarHud(double t_s, const std::vector<CarFrame>& frames) {
    const float lh = line_height, pad = lh * 0.6f;
    const Color white{1, 1, 1, 1}, dim{0.85f, 0.9f, 0.95f, 1};
    const TextPanel panel = DrawTextPanel(t_s, 0.30f);
    const float panel_w = panel.w, panel_h = panel.h;
    float ty = panel.first_lane_y;
    char buf[256];
    constexpr double kDeg = 180.0 / std::numbers::pi;
    for (size_t k = 0; k < lanes.size(); ++k) {
      const CarFrame& f = frames[k];
      Rect(2 * pad, ty - lh * 0.7f, lh * 0.7f, lh * 0.7f, kLaneColors[k % std::size(kLaneColors)]);
      Text(lanes[k].label + (f.stopped ? "   stopped" : ""), 2 * pad + lh, ty, white);
      ty += lh;
      std::snprintf(buf, sizeof buf, "%.1f km/h   x %.1f m   y %+.2f m", f.v_mps * 3.6, f.x_m,
                    f.y_m);
      Text(buf, 2 * pad, ty, dim);
      ty += lh;
      std::snprintf(buf, sizeof buf, "ψ %.0f°   r %+.0f °/s   δ %+.1f°", f.yaw_rad * kDeg,
                    f.yaw_rate_radps * kDeg, f.steer_rad * kDeg);
      Text(buf, 2 * pad, ty, dim);
      ty += lh * 1.6f;
    }
    // Legend: surfaces, then the force arrows' key.
    const auto legend = Legend();
    float ly = pad + panel_h + pad;
    const float legend_h = lh * (1.4f + legend.size() + (def.forces ? 1.0f : 0.0f)) + 0.4f * lh;
    Panel(pad, ly, panel_w, legend_h);
    ly += lh * 1.1f;
    Text("road", 2 * pad, ly, white);
    for (const auto& [text, c] : legend) {
      ly += lh;
      Rect(2 * pad, ly - lh * 0.7f, lh * 0.9f, lh * 0.7f, c);
      Text(text, 2 * pad + 1.3f * lh, ly, dim);
    }
    if (def.forces) {
      ly += lh;
      float x = Text("forces:", 2 * pad, ly, dim);
      x = Text(" Fx", x, ly, kFxColor);
      x = Text(" Fy", x, ly, kFyColor);
      Text(" (1 m = 2.5 kN)", x, ly, dim);
    }
    // Charts down the right: each lane's four wheel slips with λd, then yaw rate and steering.
    const size_t n_charts = lanes.size() + 2;
    const float cw = def.width * 0.28f, cx0 = def.width - cw - pad;
    const float block = (def.height - pad) / static_cast<float>(n_charts);
    const float ch = std::max(block - pad - 2.8f * lh, 2.0f * lh);
    const double t1 = std::max(t_s, 3.0), t0 = t1 - 3.0;
    for (size_t k = 0; k < lanes.size(); ++k) {
      const CarLane& c = *cars[k];
      std::vector<Series> series;
      std::vector<std::pair<std::string, Color>> words;
      for (int w = 0; w < kCarWheels; ++w) {
        series.push_back({CarSeries(k, c.cols.w[w][kSlip], t0, t_s), kWheelColors[w]});
        words.push_back({std::string(kCarWheelNames[w]), kWheelColors[w]});
      }
      series.push_back({CarSeries(k, c.cols.w[0][kSlipRef], t0, t_s), white, true});
      words.push_back({"- - λd", white});
      Chart(cx0, pad + k * block, cw, ch, "slip λ " + lanes[k].label, words,
            {0.0, 0.3, 3, "%.1f", true}, t0, t1, series);
    }
    for (int chart = 0; chart < 2; ++chart) {
      std::vector<Series> series;
      std::vector<std::pair<std::string, Color>> words;
      for (size_t k = 0; k < lanes.size(); ++k) {
        const Color lc = kLaneColors[k % std::size(kLaneColors)];
        series.push_back(
            {CarSeries(k, chart == 0 ? cars[k]->cols.yaw_rate : cars[k]->cols.steer, t0, t_s), lc});
        if (lanes.size() > 1) words.push_back({lanes[k].label, lc});
      }
      const double top = chart == 0 ? yaw_rate_axis_degps : steer_axis_deg;
      Chart(cx0, pad + (lanes.size() + chart) * block, cw, ch,
            chart == 0 ? "yaw rate r [°/s]" : "steering δ [°]", words, {-top, top, 4, "%g", false},
            t0, t1, series);
    }
  }
};

Renderer::Renderer(GlContext& context, const RenderDef& def, std::vector<RenderLane> lanes)
    : impl_(std::make_unique<Impl>(context, def, std::move(lanes))) {}
Renderer::~Renderer() = default;

void Renderer::TraceGrew() {
  Impl& m = *impl_;
  if (m.car_scene) throw std::logic_error("Renderer::TraceGrew: the car's traces cannot grow");
  if (!(m.def.torque_range_nm > 0))
    throw std::logic_error("Renderer::TraceGrew: needs RenderDef::torque_range_nm");
  for (size_t k = 0; k < m.lanes.size(); ++k) m.PrepareQuarter(k);
}

double Renderer::EndTime() const {
  double t = 0.0;
  for (const RenderLane& l : impl_->lanes) {
    t = std::max(t, l.trace->Last("t_s"));
  }
  return t;
}

LaneFrame Renderer::Sample(size_t lane, double t_s) const {
  if (impl_->lanes.at(lane).is_car()) throw std::invalid_argument("renderer: a car lane");
  const auto& tr = impl_->quarter_rows[lane];
  const auto& ang = impl_->angles[lane];
  LaneFrame f;
  if (t_s >= tr.back().t_s) {
    f.row = tr.back();
    f.row.v_mps = f.row.omega_radps = 0.0;  // the run ends at the stop speed: show it at rest
    f.wheel_angle_rad = ang.back();
    f.stopped = true;
    return f;
  }
  const auto it = std::upper_bound(tr.begin(), tr.end(), t_s,
                                   [](double t, const TraceRow& r) { return t < r.t_s; });
  const size_t i = static_cast<size_t>(std::max<std::ptrdiff_t>(it - tr.begin(), 1)) - 1;
  const TraceRow &a = tr[i], &b = tr[std::min(i + 1, tr.size() - 1)];
  const double w = b.t_s > a.t_s ? (t_s - a.t_s) / (b.t_s - a.t_s) : 0.0;
  f.row = a;
  f.row.t_s = t_s;
  f.row.x_m = a.x_m + w * (b.x_m - a.x_m);
  f.row.v_mps = a.v_mps + w * (b.v_mps - a.v_mps);
  f.row.omega_radps = a.omega_radps + w * (b.omega_radps - a.omega_radps);
  f.row.slip = a.slip + w * (b.slip - a.slip);
  f.row.brake_torque_nm = a.brake_torque_nm + w * (b.brake_torque_nm - a.brake_torque_nm);
  f.wheel_angle_rad = ang[i] + w * (ang[std::min(i + 1, ang.size() - 1)] - ang[i]);
  return f;
}

CarFrame Renderer::SampleCar(size_t lane, double t_s) const {
  const Impl& m = *impl_;
  if (!m.lanes.at(lane).is_car()) throw std::invalid_argument("renderer: not a car lane");
  const TraceTable& tb = *m.lanes[lane].trace;
  const Impl::CarLane& c = *m.cars[lane];
  const CarColumns& k = c.cols;
  const size_t last = tb.rows() - 1, i = m.CarRowAt(lane, t_s), j = std::min(i + 1, last);
  const double ta = tb.at(i, k.t), tb_ = tb.at(j, k.t);
  const bool stopped = t_s >= tb.at(last, k.t);
  const double w = stopped || !(tb_ > ta) ? 0.0 : std::clamp((t_s - ta) / (tb_ - ta), 0.0, 1.0);
  auto lerp = [&](size_t col) { return tb.at(i, col) + w * (tb.at(j, col) - tb.at(i, col)); };
  CarFrame f;
  f.t_s = t_s;
  f.x_m = lerp(k.x);
  f.y_m = lerp(k.y);
  f.v_mps = stopped ? 0.0 : lerp(k.v);  // the run ends at the stop speed: show it at rest
  f.yaw_rad = lerp(k.yaw) * kRad;       // yaw_deg is continuous (unwrapped) in the trace
  f.yaw_rate_radps = stopped ? 0.0 : lerp(k.yaw_rate) * kRad;
  f.pitch_rad = lerp(k.pitch) * kRad;
  f.roll_rad = lerp(k.roll) * kRad;
  f.steer_rad = lerp(k.steer) * kRad;
  for (int n = 0; n < kCarWheels; ++n) {
    CarWheelFrame& wf = f.wheels[n];
    const auto& col = k.w[n];
    wf.omega_radps = stopped ? 0.0 : lerp(col[kOmega]);
    wf.slip = lerp(col[kSlip]);
    wf.slip_ref = lerp(col[kSlipRef]);
    wf.slip_angle_rad = lerp(col[kSlipAngle]) * kRad;
    wf.mu = lerp(col[kMu]);
    wf.fx_n = stopped ? 0.0 : lerp(col[kFx]);  // at rest: no arrows frozen at the stop speed's
    wf.fy_n = stopped ? 0.0 : lerp(col[kFy]);
    wf.fz_n = lerp(col[kFz]);
    wf.brake_torque_nm = lerp(col[kTorque]);
    wf.spin_angle_rad = c.spin[i][n] + w * (c.spin[j][n] - c.spin[i][n]);
  }
  f.stopped = stopped;
  return f;
}

std::array<double, 3> Renderer::Project(size_t lane, double x_m, double y_m, double z_m) const {
  const Impl& m = *impl_;
  const View& v = m.lane_view.at(lane);
  const Vec4 c = m.lane_view_proj[lane] *
                 Vec4(static_cast<float>(x_m), static_cast<float>(y_m), static_cast<float>(z_m), 1);
  const double nx = c.x() / c.w(), ny = c.y() / c.w(), nz = c.z() / c.w();
  const double gl_x = v.x + (nx * 0.5 + 0.5) * v.w, gl_y = v.y + (ny * 0.5 + 0.5) * v.h;
  return {gl_x, m.def.height - gl_y, 0.5 * nz + 0.5};
}

const std::vector<std::uint8_t>& Renderer::Render(double t_s) {
  Impl& m = *impl_;
  GlApi& gl = m.gl;
  const RenderDef& d = m.def;
  std::vector<LaneFrame> qf;
  std::vector<CarFrame> cf;
  for (size_t i = 0; i < m.lanes.size(); ++i) {
    if (m.car_scene) {
      cf.push_back(SampleCar(i, t_s));
    } else {
      qf.push_back(Sample(i, t_s));
    }
  }
  const size_t n = m.lanes.size();
  // The HUD first, recorded only (drawn last, over everything): pixel coordinates over the
  // whole image, y down.
  m.hud_v.clear();
  m.hud_draws.clear();
  m.hud_panels.clear();
  m.hud_depth = -1.0f;
  if (m.car_scene && n > 1) {
    const int band = d.height / static_cast<int>(n);
    for (size_t k = 1; k < n; ++k)
      m.Rect(0, static_cast<float>(k * band) - 1.5f, static_cast<float>(d.width), 3.0f,
             {0.05f, 0.07f, 0.10f, 1});
  }
  if (d.hud) {
    if (m.car_scene) {
      m.DrawCarHud(t_s, cf);
    } else {
      m.DrawQuarterHud(t_s, qf);
    }
  }
  std::vector<float> hud_v = std::move(m.hud_v);
  std::vector<Impl::HudDraw> hud_draws = std::move(m.hud_draws);
  const std::vector<std::array<float, 4>> panels = std::move(m.hud_panels);

  gl.BindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  gl.Viewport(0, 0, d.width, d.height);
  gl.ClearColor(0.62f, 0.78f, 0.92f, 1.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.Enable(GL_DEPTH_TEST);
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  if (!panels.empty()) {
    // The panels' area at the near plane in the depth buffer only: the scene fails the depth
    // test there, so llvmpipe shades nothing under the panels (~40 % of a split-screen frame).
    // What is drawn without the depth test (force arrows, top-view wheels) the HUD covers.
    m.BeginHud(static_cast<float>(d.width), static_cast<float>(d.height));
    for (const auto& p : panels) m.Rect(p[0], p[1], p[2], p[3], kPanelColor);
    gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    m.FlushHud();
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  }
  if (m.car_scene && n > 1) {
    // Split screen: each car in its own band, on its own copy of the road, top to bottom.
    const int band = d.height / static_cast<int>(n);
    for (size_t k = 0; k < n; ++k) {
      const int y0 = k + 1 == n ? 0 : d.height - static_cast<int>(k + 1) * band;
      const int h = k + 1 == n ? d.height - static_cast<int>(n - 1) * band : band;
      m.DrawView({0, y0, d.width, h}, {k}, t_s, qf, cf);
    }
  } else {
    std::vector<size_t> all(n);
    for (size_t k = 0; k < n; ++k) all[k] = k;
    m.DrawView({0, 0, d.width, d.height}, all, t_s, qf, cf);
  }

  // The HUD as recorded above.
  gl.Viewport(0, 0, d.width, d.height);
  gl.Disable(GL_DEPTH_TEST);
  m.BeginHud(static_cast<float>(d.width), static_cast<float>(d.height));
  m.hud_v = std::move(hud_v);
  m.hud_draws = std::move(hud_draws);
  m.FlushHud();

  gl.Finish();
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, d.width, d.height, GL_RGBA, GL_UNSIGNED_BYTE, m.pixels.data());
  // GL's origin is bottom-left: flip so the first row is the top of the image.
  const size_t row = static_cast<size_t>(d.width) * 4;
  for (int yy = 0; yy < d.height; ++yy) {
    std::copy_n(m.pixels.data() + (d.height - 1 - yy) * row, row, m.flipped.data() + yy * row);
  }
  return m.flipped;
}

}  // namespace brakelab
