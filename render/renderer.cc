#include "brakelab/render/renderer.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>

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

constexpr const char* kFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
constexpr double kLaneSpacing_m = 3.5;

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

Mat4 Ortho(float l, float r, float b, float t) {
  Mat4 m = Mat4::Identity();
  m(0, 0) = 2 / (r - l);
  m(1, 1) = 2 / (t - b);
  m(2, 2) = -1;
  m(0, 3) = -(r + l) / (r - l);
  m(1, 3) = -(t + b) / (t - b);
  return m;
}

Mat4 Box(const Vec3& centre, const Vec3& size, float rot_y = 0.0f) {
  Eigen::Affine3f a =
      Eigen::Translation3f(centre) * Eigen::AngleAxisf(rot_y, Vec3::UnitY()) * Eigen::Scaling(size);
  return a.matrix();
}

struct Color {
  float r, g, b, a = 1.0f;
};

Color SurfaceColor(const std::string& label) {
  static const std::map<std::string, Color> kColors = {{"dry_asphalt", {0.22f, 0.22f, 0.24f}},
                                                       {"wet_asphalt", {0.16f, 0.20f, 0.28f}},
                                                       {"dry_concrete", {0.62f, 0.62f, 0.60f}},
                                                       {"cobblestone_dry", {0.52f, 0.42f, 0.32f}},
                                                       {"cobblestone_wet", {0.34f, 0.28f, 0.24f}},
                                                       {"snow", {0.93f, 0.95f, 0.98f}},
                                                       {"ice", {0.70f, 0.88f, 0.95f}}};
  const auto it = kColors.find(label);
  return it != kColors.end() ? it->second : Color{0.45f, 0.30f, 0.55f};
}

const Color kLaneColors[] = {{0.85f, 0.20f, 0.15f}, {0.15f, 0.45f, 0.85f}, {0.95f, 0.65f, 0.10f},
                             {0.20f, 0.70f, 0.30f}, {0.60f, 0.25f, 0.75f}, {0.10f, 0.70f, 0.70f}};

// --- shaders -------------------------------------------------------------------------------
constexpr const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 nrm;
uniform mat4 mvp;
uniform mat4 model;
out vec3 n_world;
void main() {
  n_world = mat3(model) * nrm;
  gl_Position = mvp * vec4(pos, 1.0);
})";
constexpr const char* kMeshFs = R"(#version 330 core
in vec3 n_world;
uniform vec4 color;
uniform int lit;
out vec4 frag;
void main() {
  vec3 l = normalize(vec3(-0.35, -0.55, 0.76));
  float d = lit == 1 ? 0.35 + 0.65 * max(dot(normalize(n_world), l), 0.0) : 1.0;
  frag = vec4(color.rgb * d, color.a);
})";
constexpr const char* kHudVs = R"(#version 330 core
layout(location = 0) in vec2 pos;
layout(location = 1) in vec2 uv;
uniform mat4 proj;
out vec2 tex_uv;
void main() { tex_uv = uv; gl_Position = proj * vec4(pos, 0.0, 1.0); })";
constexpr const char* kHudFs = R"(#version 330 core
in vec2 tex_uv;
uniform sampler2D atlas;
uniform int textured;
uniform vec4 color;
out vec4 frag;
void main() {
  float a = textured == 1 ? texture(atlas, tex_uv).r : 1.0;
  frag = vec4(color.rgb, color.a * a);
})";

}  // namespace

CameraMode ParseCameraMode(const std::string& name) {
  if (name == "side") return CameraMode::kSide;
  if (name == "chase") return CameraMode::kChase;
  if (name == "fixed") return CameraMode::kFixed;
  throw std::invalid_argument("--camera: expected side, chase or fixed, got '" + name + "'");
}

struct Renderer::Impl {
  GlApi gl;
  RenderDef def;
  std::vector<RenderLane> lanes;
  std::vector<std::vector<double>> angles;                    // wheel angle per trace row
  std::vector<std::vector<std::pair<double, double>>> skids;  // [x0, x1] per lane
  GLuint fbo = 0, color_rb = 0, depth_rb = 0;
  GLuint mesh_prog = 0, hud_prog = 0;
  GLuint cube_vao = 0, cube_vbo = 0, cyl_vao = 0, cyl_vbo = 0, disc_vao = 0, disc_vbo = 0;
  GLuint hud_vao = 0, hud_vbo = 0, atlas = 0;
  GLsizei cube_n = 0, cyl_n = 0, disc_n = 0;
  struct Glyph {
    float u0, v0, u1, v1, w, h, left, top, advance;
  };
  std::map<unsigned, Glyph> glyphs;
  float line_height = 16;
  double peak_torque_nm = 0.0;     // over every lane's trace
  double torque_axis_nm = 3000.0;  // top of the torque chart: NiceCeiling(peak)
  std::vector<std::uint8_t> pixels, flipped;
  Mat4 view_proj;

  Impl(GlContext& ctx, const RenderDef& d, std::vector<RenderLane> l)
      : gl(ctx), def(d), lanes(std::move(l)) {
    for (const RenderLane& lane : lanes) {
      if (!lane.trace || lane.trace->empty()) throw std::invalid_argument("renderer: empty trace");
      const auto& tr = *lane.trace;
      std::vector<double> a(tr.size(), 0.0);
      for (size_t i = 1; i < tr.size(); ++i) {
        a[i] = a[i - 1] +
               0.5 * (tr[i].omega_radps + tr[i - 1].omega_radps) * (tr[i].t_s - tr[i - 1].t_s);
      }
      angles.push_back(std::move(a));
      // Skid marks where the wheel is locked (ωR < 0.05 v) or slip passes 0.3.
      std::vector<std::pair<double, double>> sk;
      bool on = false;
      for (const TraceRow& r : tr) {
        const bool skid = (r.omega_radps * lane.wheel_radius_m < 0.05 * r.v_mps) || r.slip > 0.3;
        if (skid && !on) sk.push_back({r.x_m, r.x_m});
        if (skid) sk.back().second = r.x_m;
        on = skid;
      }
      skids.push_back(std::move(sk));
      for (const TraceRow& r : tr) peak_torque_nm = std::max(peak_torque_nm, r.brake_torque_nm);
    }
    torque_axis_nm = NiceCeiling(peak_torque_nm);
    CreateTargets();
    mesh_prog = Program(kMeshVs, kMeshFs);
    hud_prog = Program(kHudVs, kHudFs);
    CreateMeshes();
    CreateFont();
    pixels.resize(static_cast<size_t>(def.width) * def.height * 4);
    flipped.resize(pixels.size());
  }

  ~Impl() {
    gl.DeleteProgram(mesh_prog);
    gl.DeleteProgram(hud_prog);
    const GLuint vaos[] = {cube_vao, cyl_vao, disc_vao, hud_vao};
    const GLuint vbos[] = {cube_vbo, cyl_vbo, disc_vbo, hud_vbo};
    gl.DeleteVertexArrays(4, vaos);
    gl.DeleteBuffers(4, vbos);
    gl.DeleteTextures(1, &atlas);
    gl.DeleteRenderbuffers(1, &color_rb);
    gl.DeleteRenderbuffers(1, &depth_rb);
    gl.DeleteFramebuffers(1, &fbo);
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
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
                           reinterpret_cast<void*>(2 * sizeof(float)));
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
    for (unsigned c : {0x03BBu, 0x03B8u, 0x2248u, 0x2192u, 0x0394u})
      codes.push_back(c);  // λ θ ≈ → Δ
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
  void Mesh(GLuint vao, GLsizei n, const Mat4& model, Color c, bool lit = true) {
    const Mat4 mvp = view_proj * model;
    gl.UniformMatrix4fv(gl.GetUniformLocation(mesh_prog, "mvp"), 1, GL_FALSE, mvp.data());
    gl.UniformMatrix4fv(gl.GetUniformLocation(mesh_prog, "model"), 1, GL_FALSE, model.data());
    gl.Uniform4f(gl.GetUniformLocation(mesh_prog, "color"), c.r, c.g, c.b, c.a);
    gl.Uniform1i(gl.GetUniformLocation(mesh_prog, "lit"), lit ? 1 : 0);
    gl.BindVertexArray(vao);
    gl.DrawArrays(GL_TRIANGLES, 0, n);
  }

  void HudQuads(const std::vector<float>& v, Color c, bool textured, GLenum mode = GL_TRIANGLES) {
    if (v.empty()) return;
    gl.Uniform4f(gl.GetUniformLocation(hud_prog, "color"), c.r, c.g, c.b, c.a);
    gl.Uniform1i(gl.GetUniformLocation(hud_prog, "textured"), textured ? 1 : 0);
    gl.BindVertexArray(hud_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, hud_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(),
                  GL_STREAM_DRAW);
    gl.DrawArrays(mode, 0, static_cast<GLsizei>(v.size() / 4));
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
};

Renderer::Renderer(GlContext& context, const RenderDef& def, std::vector<RenderLane> lanes)
    : impl_(std::make_unique<Impl>(context, def, std::move(lanes))) {}
Renderer::~Renderer() = default;

double Renderer::EndTime() const {
  double t = 0.0;
  for (const RenderLane& l : impl_->lanes) t = std::max(t, l.trace->back().t_s);
  return t;
}

LaneFrame Renderer::Sample(size_t lane, double t_s) const {
  const auto& tr = *impl_->lanes[lane].trace;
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

const std::vector<std::uint8_t>& Renderer::Render(double t_s) {
  Impl& m = *impl_;
  GlApi& gl = m.gl;
  const RenderDef& d = m.def;
  std::vector<LaneFrame> frames;
  for (size_t i = 0; i < m.lanes.size(); ++i) frames.push_back(Sample(i, t_s));
  double lead_x = 0.0;
  for (const LaneFrame& f : frames) lead_x = std::max(lead_x, f.row.x_m);
  const float lanes_y = static_cast<float>((m.lanes.size() - 1) * kLaneSpacing_m);

  gl.BindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  gl.Viewport(0, 0, d.width, d.height);
  gl.ClearColor(0.62f, 0.78f, 0.92f, 1.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.Enable(GL_DEPTH_TEST);
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);

  // Camera: side view follows the leading vehicle; chase sits behind it; fixed frames the start.
  const float cx = static_cast<float>(lead_x);
  Vec3 eye(cx, -7.0f - 1.2f * lanes_y, 2.2f + 1.1f * lanes_y),
      at(cx, 0.5f * lanes_y, 0.6f);  // side
  switch (d.camera) {
    case CameraMode::kSide:
      break;
    case CameraMode::kChase:
      eye = Vec3(cx - 9.0f, -3.0f, 3.0f);
      at = Vec3(cx + 4.0f, 0.5f * lanes_y, 0.4f);
      break;
    case CameraMode::kFixed:
      eye = Vec3(10.0f, -25.0f - lanes_y, 8.0f);
      at = Vec3(14.0f, 0.5f * lanes_y, 0.0f);
      break;
  }
  m.view_proj = Perspective(0.75f, static_cast<float>(d.width) / d.height, 0.1f, 500.0f) *
                LookAt(eye, at, Vec3::UnitZ());
  gl.UseProgram(m.mesh_prog);

  // Ground and road: one coloured slab per surface segment, clipped to the visible range.
  const float x_lo = cx - 80.0f, x_hi = cx + 120.0f;
  m.Mesh(m.cube_vao, m.cube_n, Box(Vec3(cx, 0, -0.15f), Vec3(400, 400, 0.2f)),
         {0.36f, 0.55f, 0.30f});
  const float road_w = static_cast<float>(m.lanes.size() * kLaneSpacing_m) + 1.0f;
  for (size_t i = 0; i < d.road.size(); ++i) {
    const float s = std::max(static_cast<float>(d.road[i].start_m), i == 0 ? x_lo : -1e9f);
    const float e = i + 1 < d.road.size() ? static_cast<float>(d.road[i + 1].start_m) : x_hi;
    const float a = std::max(s, x_lo), b = std::min(e, x_hi);
    if (b <= a) continue;
    m.Mesh(m.cube_vao, m.cube_n,
           Box(Vec3(0.5f * (a + b), 0.5f * lanes_y, -0.05f), Vec3(b - a, road_w, 0.1f)),
           SurfaceColor(d.road[i].label));
  }
  // Lane markings: solid edges, dashed dividers between lanes.
  for (float y :
       {-0.5f * road_w + 0.5f * lanes_y + 0.15f, 0.5f * road_w + 0.5f * lanes_y - 0.15f}) {
    m.Mesh(m.cube_vao, m.cube_n,
           Box(Vec3(0.5f * (x_lo + x_hi), y, 0.002f), Vec3(x_hi - x_lo, 0.12f, 0.004f)),
           {0.95f, 0.95f, 0.9f}, false);
  }
  for (size_t k = 1; k < m.lanes.size(); ++k) {
    const float y = static_cast<float>((k - 0.5) * kLaneSpacing_m);
    for (float x = std::floor(x_lo / 6) * 6; x < x_hi; x += 6) {
      m.Mesh(m.cube_vao, m.cube_n, Box(Vec3(x + 1.5f, y, 0.002f), Vec3(3.0f, 0.1f, 0.004f)),
             {0.95f, 0.95f, 0.9f}, false);
    }
  }
  // Distance markers every 5 m (posts on the far verge, behind the vehicles; labelled in the HUD
  // pass).
  std::vector<std::pair<Vec3, int>> marker_labels;
  for (int x = static_cast<int>(std::ceil(std::max(x_lo, 0.0f) / 5)) * 5; x < x_hi; x += 5) {
    const bool major = x % 10 == 0;
    const float hgt = major ? 0.8f : 0.5f;
    const float post_y = 0.5f * lanes_y + 0.5f * road_w + 0.4f;
    m.Mesh(m.cube_vao, m.cube_n,
           Box(Vec3(static_cast<float>(x), post_y, hgt / 2), Vec3(0.08f, 0.08f, hgt)),
           {0.97f, 0.97f, 0.97f});
    m.Mesh(m.cube_vao, m.cube_n,
           Box(Vec3(static_cast<float>(x), 0.5f * lanes_y, 0.003f),
               Vec3(0.06f, road_w - 0.6f, 0.004f)),
           {0.85f, 0.85f, 0.8f, 0.5f}, false);
    marker_labels.push_back({Vec3(static_cast<float>(x), post_y, hgt + 0.15f), x});
  }

  // Vehicles: skid marks, blob shadow, body, wheel with spokes.
  std::vector<std::pair<Vec3, size_t>> lane_labels;
  for (size_t k = 0; k < m.lanes.size(); ++k) {
    const LaneFrame& f = frames[k];
    const float y = static_cast<float>(k * kLaneSpacing_m);
    const float r = static_cast<float>(m.lanes[k].wheel_radius_m);
    const float x = static_cast<float>(f.row.x_m);
    for (const auto& [s, e] : m.skids[k]) {
      const float a = static_cast<float>(s), b = std::min(static_cast<float>(e), x);
      if (b > a)
        m.Mesh(m.cube_vao, m.cube_n,
               Box(Vec3(0.5f * (a + b), y - 0.6f, 0.006f), Vec3(b - a, 0.38f, 0.004f)),
               {0.05f, 0.05f, 0.05f, 0.85f}, false);
    }
    gl.DepthMask(GL_FALSE);
    m.Mesh(m.disc_vao, m.disc_n, Box(Vec3(x, y, 0.008f), Vec3(1.6f, 1.0f, 1.0f)), {0, 0, 0, 0.35f},
           false);
    gl.DepthMask(GL_TRUE);
    lane_labels.push_back({Vec3(x, y, r + 1.6f), k});
    const Color body = kLaneColors[k % std::size(kLaneColors)];
    m.Mesh(m.cube_vao, m.cube_n, Box(Vec3(x, y, r + 0.55f), Vec3(2.2f, 1.0f, 0.55f)), body);
    m.Mesh(m.cube_vao, m.cube_n, Box(Vec3(x - 0.2f, y, r + 1.0f), Vec3(1.1f, 0.9f, 0.4f)),
           {0.75f, 0.85f, 0.95f});
    // Wheel on the near side. Positive ω rolls forward: rotation about +y.
    const float ang = static_cast<float>(f.wheel_angle_rad);
    const Vec3 hub(x, y - 0.62f, r);
    m.Mesh(m.cyl_vao, m.cyl_n, Box(hub, Vec3(r, 0.24f, r)), {0.08f, 0.08f, 0.08f});
    m.Mesh(m.cyl_vao, m.cyl_n, Box(hub + Vec3(0, -0.121f, 0), Vec3(0.68f * r, 0.01f, 0.68f * r)),
           {0.72f, 0.72f, 0.75f});
    for (int s = 0; s < 5; ++s) {
      const float a = ang + 2 * std::numbers::pi_v<float> * s / 5;
      const Vec3 c = hub + Vec3(0.34f * r * std::cos(a), -0.13f, -0.34f * r * std::sin(a));
      m.Mesh(m.cube_vao, m.cube_n, Box(c, Vec3(0.62f * r, 0.015f, 0.07f * r), a),
             s == 0 ? Color{0.85f, 0.15f, 0.1f} : Color{0.25f, 0.25f, 0.28f});
    }
  }

  // HUD: pixel coordinates, y down.
  gl.Disable(GL_DEPTH_TEST);
  gl.UseProgram(m.hud_prog);
  const Mat4 proj = Ortho(0, static_cast<float>(d.width), static_cast<float>(d.height), 0);
  gl.UniformMatrix4fv(gl.GetUniformLocation(m.hud_prog, "proj"), 1, GL_FALSE, proj.data());
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, m.atlas);
  gl.Uniform1i(gl.GetUniformLocation(m.hud_prog, "atlas"), 0);
  const Color white{1, 1, 1, 1}, dim{0.85f, 0.9f, 0.95f, 1};
  // Marker labels, projected from the world.
  for (const auto& [p, metres] : marker_labels) {
    const Eigen::Vector4f c = m.view_proj * Eigen::Vector4f(p.x(), p.y(), p.z(), 1.0f);
    if (c.w() <= 0) continue;
    const float sx = (c.x() / c.w() * 0.5f + 0.5f) * d.width,
                sy = (0.5f - c.y() / c.w() * 0.5f) * d.height;
    if (sx > 0 && sx < d.width)
      m.Text(std::to_string(metres) + " m", sx - 12, sy, {0.1f, 0.1f, 0.1f, 1});
  }
  // Surface labels at the start of each visible road segment, on the far verge.
  for (const RoadStripe& seg : d.road) {
    const float sx0 = std::max(static_cast<float>(seg.start_m), cx - 8.0f);  // ~ the left edge
    if (sx0 > x_hi) continue;
    const Eigen::Vector4f c =
        m.view_proj *
        Eigen::Vector4f(sx0 + 0.5f, 0.5f * lanes_y + 0.5f * road_w - 0.6f, 0.0f, 1.0f);
    if (c.w() <= 0) continue;
    const float px = (c.x() / c.w() * 0.5f + 0.5f) * d.width,
                py = (0.5f - c.y() / c.w() * 0.5f) * d.height;
    if (px > -200 && px < d.width)
      m.Text(seg.label, std::max(px, 4.0f), py, {1.0f, 0.95f, 0.55f, 1});
  }
  // Lane labels above each vehicle.
  for (const auto& [p, k] : lane_labels) {
    const Eigen::Vector4f c = m.view_proj * Eigen::Vector4f(p.x(), p.y(), p.z(), 1.0f);
    if (c.w() <= 0) continue;
    const float sx = (c.x() / c.w() * 0.5f + 0.5f) * d.width,
                sy = (0.5f - c.y() / c.w() * 0.5f) * d.height;
    const std::string& label = m.lanes[k].label;
    m.Rect(sx - 0.3f * m.line_height * label.size() - 4, sy - m.line_height,
           0.6f * m.line_height * label.size() + 8, 1.2f * m.line_height,
           {0.05f, 0.07f, 0.10f, 0.6f});
    m.Text(label, sx - 0.3f * m.line_height * label.size(), sy,
           kLaneColors[k % std::size(kLaneColors)]);
  }
  if (d.hud) {
    const float lh = m.line_height, pad = lh * 0.6f;
    const float panel_w = d.width * 0.34f, panel_h = lh * (1.6f + 4.0f * m.lanes.size()) + pad;
    m.Rect(pad, pad, panel_w, panel_h, {0.05f, 0.07f, 0.10f, 0.72f});
    float ty = pad + lh * 1.1f;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s   t = %.2f s", d.title.c_str(), t_s);
    m.Text(buf, 2 * pad, ty, white);
    ty += lh * 1.5f;
    for (size_t k = 0; k < m.lanes.size(); ++k) {
      const TraceRow& r = frames[k].row;
      const Color c = kLaneColors[k % std::size(kLaneColors)];
      m.Rect(2 * pad, ty - lh * 0.7f, lh * 0.7f, lh * 0.7f, c);
      m.Text(m.lanes[k].label + (frames[k].stopped ? "   stopped" : ""), 2 * pad + lh, ty, white);
      ty += lh;
      std::snprintf(buf, sizeof buf, "%.1f km/h (%.2f m/s)   distance %.2f m", r.v_mps * 3.6,
                    r.v_mps, r.x_m);
      m.Text(buf, 2 * pad, ty, dim);
      ty += lh;
      std::snprintf(buf, sizeof buf, "slip λ %.3f (λd %.3f)   brake %.0f N·m", r.slip, r.slip_ref,
                    r.brake_torque_nm);
      m.Text(buf, 2 * pad, ty, dim);
      ty += lh * 1.6f;
    }
    // Strip charts: slip (with its reference) and brake torque over the last 3 s, on fixed
    // axes with gridlines and tick values, so a viewer reads numbers, not just shapes. Slip is
    // drawn on [0, 0.3] (an ABS band; a locking wheel pins the line at the top, labelled 0.3+);
    // torque on [0, NiceCeiling of the runs' peak].
    const float cw = d.width * 0.30f, ch = d.height * 0.16f, cx0 = d.width - cw - pad;
    const double t1 = std::max(t_s, 3.0), t0 = t1 - 3.0;
    const char* names[] = {"slip λ (dashed: λd)", "brake torque [N·m]"};
    const Color grid{0.55f, 0.6f, 0.65f, 0.45f}, tick{0.75f, 0.8f, 0.85f, 1};
    for (int chart = 0; chart < 2; ++chart) {
      const float cy = pad + chart * (ch + 3.6f * lh);
      m.Rect(cx0, cy, cw, ch + 2.8f * lh, {0.05f, 0.07f, 0.10f, 0.72f});
      m.Text(names[chart], cx0 + pad, cy + lh, white);
      const float label_w = 3.2f * lh;  // room for the tick values on the left
      const float px0 = cx0 + pad + label_w, pw = cw - 2 * pad - label_w;
      const float py = cy + 1.9f * lh, phh = ch - 0.2f * lh;
      const double lo = 0.0, hi = chart == 0 ? 0.3 : m.torque_axis_nm;
      for (int k = 0; k <= 3; ++k) {
        const double value = lo + (hi - lo) * k / 3.0;
        m.StripChart(px0, py, pw, phh, {{t0, value}, {t1, value}}, t0, t1, lo, hi, grid);
        char label[32];
        if (chart == 0) {
          std::snprintf(label, sizeof label, k == 3 ? "%.1f+" : "%.1f", value);
        } else {
          std::snprintf(label, sizeof label, "%.0f", value);
        }
        const float yy = py + phh - static_cast<float>(k) / 3.0f * phh + 0.35f * lh;
        m.Text(label, cx0 + pad, yy, tick);
      }
      char tl[32], tr[32];
      std::snprintf(tl, sizeof tl, "%.1f s", t0);
      std::snprintf(tr, sizeof tr, "%.1f s", t1);
      m.Text(tl, px0, py + phh + 1.05f * lh, tick);
      m.Text(tr, px0 + pw - 2.6f * lh, py + phh + 1.05f * lh, tick);
      for (size_t k = 0; k < m.lanes.size(); ++k) {
        std::vector<std::pair<double, double>> pts, ref;
        for (const TraceRow& r : *m.lanes[k].trace) {
          if (r.t_s < t0 || r.t_s > t_s) continue;
          pts.push_back({r.t_s, chart == 0 ? r.slip : r.brake_torque_nm});
          if (chart == 0 && k == 0) ref.push_back({r.t_s, r.slip_ref});
        }
        gl.LineWidth(2.0f);  // the data lines stand out from the 1-pixel grid
        m.StripChart(px0, py, pw, phh, pts, t0, t1, lo, hi,
                     kLaneColors[k % std::size(kLaneColors)]);
        gl.LineWidth(1.0f);
        if (!ref.empty()) {
          std::vector<std::pair<double, double>> dashes;
          for (size_t i = 0; i < ref.size(); i += 80) {
            dashes.assign(ref.begin() + static_cast<long>(i),
                          ref.begin() + static_cast<long>(std::min(i + 40, ref.size())));
            m.StripChart(px0, py, pw, phh, dashes, t0, t1, lo, hi, white);
          }
        }
      }
    }
  }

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
