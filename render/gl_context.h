// Off-screen OpenGL contexts (docs/design.md §5). A backend seam: OSMesa (Debian 12's Mesa 22.3, a
// core 3.3 context through OSMesaCreateContextAttribs, llvmpipe) and EGL (surfaceless, for Mesa
// ≥ 25.1 without OSMesa, or a GPU). Both render into an FBO owned by the renderer.
#ifndef BRAKELAB_RENDER_GL_CONTEXT_H_
#define BRAKELAB_RENDER_GL_CONTEXT_H_

#include <memory>
#include <stdexcept>
#include <string>

namespace brakelab {

enum class GlBackend { kAuto, kOsMesa, kEgl };

// Parses "osmesa" | "egl" | "auto"; throws std::invalid_argument otherwise.
GlBackend ParseGlBackend(const std::string& name);

class GlContextError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual std::string Name() const = 0;  // "osmesa" or "egl"
  // The GL function address for `name` (for the loader in gl_api.h).
  virtual void* ProcAddress(const char* name) const = 0;
};

// Creates a current context of the given size, or throws GlContextError saying what failed
// (kAuto tries OSMesa, then EGL, and reports both failures).
std::unique_ptr<GlContext> CreateGlContext(GlBackend backend, int width, int height);

}  // namespace brakelab

#endif  // BRAKELAB_RENDER_GL_CONTEXT_H_
