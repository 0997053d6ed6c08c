#include "brakelab/render/gl_api.h"

#include <string>

namespace brakelab {

GlApi::GlApi(const GlContext& ctx) {
#define BRAKELAB_GL_LOAD(type, name)                          \
  name = reinterpret_cast<type>(ctx.ProcAddress("gl" #name)); \
  if (!name) throw GlContextError(ctx.Name() + ": OpenGL function gl" #name " is missing");
  BRAKELAB_GL_FUNCTIONS(BRAKELAB_GL_LOAD)
#undef BRAKELAB_GL_LOAD
}

}  // namespace brakelab
