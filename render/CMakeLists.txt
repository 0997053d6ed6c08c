# render/: off-screen OpenGL (OSMesa, EGL), the scene renderer with HUD, and the MP4/PNG writer.
# It reads run traces only (docs/design.md §1). Built only with BRAKELAB_RENDER (default ON):
# this is the only folder that looks for OSMesa, EGL, FFmpeg and FreeType. The BRAKELAB_ prefix
# keeps these imported targets apart from a consumer's own (brakelabConfig.cmake re-creates them).
pkg_check_modules(BRAKELAB_OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(BRAKELAB_EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(BRAKELAB_FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil
                  libswscale)
find_package(Freetype REQUIRED)
add_library(brakelab_render gl_context.cc gl_api.cc renderer.cc video_writer.cc)
target_include_directories(brakelab_render PUBLIC $<BUILD_INTERFACE:${BRAKELAB_INCLUDE_DIR}>)
target_link_libraries(brakelab_render PUBLIC brakelab_sim
  PRIVATE PkgConfig::BRAKELAB_OSMESA PkgConfig::BRAKELAB_EGL PkgConfig::BRAKELAB_FFMPEG
          Freetype::Freetype)
# gl_api.h includes the GL headers and is used inside render/ only: not installed.
brakelab_package_library(brakelab_render render EXPORT brakelabRenderTargets EXCLUDE gl_api.h)
