# app/: the `brakelab` command-line tool. Wires scenes, plants and controllers together.
set(version_header ${CMAKE_CURRENT_BINARY_DIR}/generated/brakelab_version_info.h)
add_custom_target(brakelab_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUTPUT=${version_header} -P ${PROJECT_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${version_header}
  COMMENT "" VERBATIM)
add_library(brakelab_app commands.cc fd_io.cc figures.cc output.cc parallel_runs.cc progress.cc
  out_dir.cc publish.cc regtest_command.cc sweep_command.cc version.cc
  worker_pool.cc)
add_dependencies(brakelab_app brakelab_version)
target_include_directories(brakelab_app PUBLIC $<BUILD_INTERFACE:${BRAKELAB_INCLUDE_DIR}>
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(brakelab_app PUBLIC brakelab_config
  PRIVATE Threads::Threads)  # the trace's formatting thread (app/output.h)

# `brakelab render` needs OpenGL (OSMesa pulls in Mesa's LLVM), FFmpeg and FreeType: about 150
# shared libraries and 0.15 s of dynamic loading at every start. So the render command lives in
# its own library and executable, and `brakelab` hands `render` over to `brakelab-render` (same
# folder) by exec; run, compare, sweep and validate start without loading any of it. Without
# BRAKELAB_RENDER there is no brakelab-render, and `brakelab render` says it cannot start it.
add_executable(brakelab main.cc)
target_link_libraries(brakelab PRIVATE brakelab_app CLI11::CLI11)
install(TARGETS brakelab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
# The scenes, sweeps and regtest suites, as <prefix>/share/brakelab/scenes/: `brakelab regtest
# car` finds its suite there by name (ResolveSuitePath), and the suites' scenes beside it.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/brakelab/scenes
        COMPONENT runtime FILES_MATCHING PATTERN "*.toml" PATTERN "*.md")

if(BRAKELAB_RENDER)
  add_library(brakelab_app_render render_command.cc)
  target_link_libraries(brakelab_app_render PUBLIC brakelab_app brakelab_render)

  add_executable(brakelab-render main.cc)
  target_compile_definitions(brakelab-render PRIVATE BRAKELAB_WITH_RENDER=1)
  target_link_libraries(brakelab-render PRIVATE brakelab_app_render CLI11::CLI11)
  install(TARGETS brakelab-render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endif()
