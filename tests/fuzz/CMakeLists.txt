# The loader fuzzer: built only with -DBRAKELAB_FUZZ=ON and clang (scripts/test does this).
add_executable(scene_fuzzer scene_fuzzer.cc)
target_link_libraries(scene_fuzzer PRIVATE brakelab_config)
target_compile_definitions(scene_fuzzer PRIVATE BRAKELAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_options(scene_fuzzer PRIVATE -fsanitize=fuzzer)
