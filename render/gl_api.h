// The OpenGL 3.3 core functions the renderer uses, loaded from the context's proc-address
// function (OSMesa and EGL both provide one), so one code path serves both backends.
#ifndef BRAKELAB_RENDER_GL_API_H_
#define BRAKELAB_RENDER_GL_API_H_

#include <GL/glcorearb.h>

#include "brakelab/render/gl_context.h"

namespace brakelab {

// One X(type, name) per function. clang-format cannot lay out an X-macro list readably.
// clang-format off
#define BRAKELAB_GL_FUNCTIONS(X) \
  X(PFNGLVIEWPORTPROC, Viewport) \
  X(PFNGLCLEARCOLORPROC, ClearColor) \
  X(PFNGLCLEARPROC, Clear) \
  X(PFNGLENABLEPROC, Enable) \
  X(PFNGLDISABLEPROC, Disable) \
  X(PFNGLBLENDFUNCPROC, BlendFunc) \
  X(PFNGLDEPTHMASKPROC, DepthMask) \
  X(PFNGLCOLORMASKPROC, ColorMask) \
  X(PFNGLREADPIXELSPROC, ReadPixels) \
  X(PFNGLFINISHPROC, Finish) \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers) \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer) \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers) \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers) \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer) \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers) \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage) \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer) \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus) \
  X(PFNGLCREATESHADERPROC, CreateShader) \
  X(PFNGLSHADERSOURCEPROC, ShaderSource) \
  X(PFNGLCOMPILESHADERPROC, CompileShader) \
  X(PFNGLGETSHADERIVPROC, GetShaderiv) \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog) \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram) \
  X(PFNGLATTACHSHADERPROC, AttachShader) \
  X(PFNGLLINKPROGRAMPROC, LinkProgram) \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv) \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog) \
  X(PFNGLDELETESHADERPROC, DeleteShader) \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram) \
  X(PFNGLUSEPROGRAMPROC, UseProgram) \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation) \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv) \
  X(PFNGLUNIFORM4FPROC, Uniform4f) \
  X(PFNGLUNIFORM3FPROC, Uniform3f) \
  X(PFNGLUNIFORM1IPROC, Uniform1i) \
  X(PFNGLUNIFORM1FPROC, Uniform1f) \
  X(PFNGLSCISSORPROC, Scissor) \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset) \
  X(PFNGLDEPTHFUNCPROC, DepthFunc) \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays) \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray) \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays) \
  X(PFNGLGENBUFFERSPROC, GenBuffers) \
  X(PFNGLBINDBUFFERPROC, BindBuffer) \
  X(PFNGLBUFFERDATAPROC, BufferData) \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers) \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray) \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer) \
  X(PFNGLDRAWARRAYSPROC, DrawArrays) \
  X(PFNGLGENTEXTURESPROC, GenTextures) \
  X(PFNGLBINDTEXTUREPROC, BindTexture) \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures) \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D) \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri) \
  X(PFNGLPIXELSTOREIPROC, PixelStorei) \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture) \
  X(PFNGLLINEWIDTHPROC, LineWidth) \
  X(PFNGLGETERRORPROC, GetError)
// clang-format on

struct GlApi {
#define BRAKELAB_GL_MEMBER(type, name) type name = nullptr;
  BRAKELAB_GL_FUNCTIONS(BRAKELAB_GL_MEMBER)
#undef BRAKELAB_GL_MEMBER
  // Loads every function; throws GlContextError naming the first one missing.
  explicit GlApi(const GlContext& ctx);
};

}  // namespace brakelab

#endif  // BRAKELAB_RENDER_GL_API_H_
