#include "brakelab/render/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>

#include <vector>

namespace brakelab {
namespace {

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext(int width, int height) : buffer_(static_cast<size_t>(width) * height * 4) {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_)
      throw GlContextError("osmesa: OSMesaCreateContextAttribs failed (no 3.3 core profile)");
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width, height)) {
      OSMesaDestroyContext(ctx_);
      throw GlContextError("osmesa: OSMesaMakeCurrent failed");
    }
  }
  ~OsMesaContext() override { OSMesaDestroyContext(ctx_); }
  std::string Name() const override { return "osmesa"; }
  void* ProcAddress(const char* name) const override {
    return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
  }

 private:
  std::vector<unsigned char> buffer_;
  OSMesaContext ctx_ = nullptr;
};

class EglContext final : public GlContext {
 public:
  EglContext() {
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display) {
      display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    }
    if (display_ == EGL_NO_DISPLAY) display_ = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (display_ == EGL_NO_DISPLAY) throw GlContextError("egl: no display");
    if (!eglInitialize(display_, nullptr, nullptr))
      throw GlContextError("egl: eglInitialize failed");
    // The default EGL_SURFACE_TYPE is EGL_WINDOW_BIT, which a surfaceless display has none of.
    const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE,
                                     EGL_PBUFFER_BIT, EGL_NONE};
    EGLConfig config;
    EGLint n = 0;
    if (!eglChooseConfig(display_, config_attribs, &config, 1, &n) || n < 1) {
      eglTerminate(display_);
      throw GlContextError("egl: no OpenGL config");
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
      eglTerminate(display_);
      throw GlContextError("egl: eglBindAPI(OpenGL) failed");
    }
    const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                  3,
                                  EGL_CONTEXT_MINOR_VERSION,
                                  3,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                  EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                  EGL_NONE};
    ctx_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, ctx_attribs);
    if (ctx_ == EGL_NO_CONTEXT) {
      eglTerminate(display_);
      throw GlContextError("egl: no 3.3 core context");
    }
    // Surfaceless: the renderer draws into its own framebuffer object.
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx_)) {
      eglDestroyContext(display_, ctx_);
      eglTerminate(display_);
      throw GlContextError("egl: surfaceless eglMakeCurrent failed");
    }
  }
  ~EglContext() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, ctx_);
    eglTerminate(display_);
  }
  std::string Name() const override { return "egl"; }
  void* ProcAddress(const char* name) const override {
    return reinterpret_cast<void*>(eglGetProcAddress(name));
  }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext ctx_ = EGL_NO_CONTEXT;
};

}  // namespace

GlBackend ParseGlBackend(const std::string& name) {
  if (name == "auto") return GlBackend::kAuto;
  if (name == "osmesa") return GlBackend::kOsMesa;
  if (name == "egl") return GlBackend::kEgl;
  throw std::invalid_argument("--gl: expected osmesa, egl or auto, got '" + name + "'");
}

std::unique_ptr<GlContext> CreateGlContext(GlBackend backend, int width, int height) {
  if (backend == GlBackend::kOsMesa) return std::make_unique<OsMesaContext>(width, height);
  if (backend == GlBackend::kEgl) return std::make_unique<EglContext>();
  std::string why;
  try {
    return std::make_unique<OsMesaContext>(width, height);
  } catch (const GlContextError& e) {
    why = e.what();
  }
  try {
    return std::make_unique<EglContext>();
  } catch (const GlContextError& e) {
    throw GlContextError("no OpenGL backend could start: " + why + "; " + e.what());
  }
}

}  // namespace brakelab
