# examples/: docs/embedding.md's code sample, built so that it keeps compiling.
add_executable(attach_to_world attach_to_world.cc)
target_link_libraries(attach_to_world PRIVATE brakelab_plugin)
add_subdirectory(controller_plugin)
