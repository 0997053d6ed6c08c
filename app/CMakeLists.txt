# app/: the `brakelab` command-line tool. Wires scenes, plants and controllers together.
add_library(brakelab_app commands.cc output.cc figures.cc progress.cc sweep_command.cc
  render_command.cc)
target_include_directories(brakelab_app PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(brakelab_app PUBLIC brakelab_scenes brakelab_render)

add_executable(brakelab main.cc)
target_link_libraries(brakelab PRIVATE brakelab_app CLI11::CLI11)
