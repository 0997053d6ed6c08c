# bench/: Google Benchmark programs. Performance is measured here, never asserted in tests.
# bare_bullet.cc includes Bullet directly: the baseline must contain no brakelab code.
add_executable(brakelab_bench plant_bench.cc vehicle_bench.cc bare_bullet.cc)
target_link_libraries(brakelab_bench PRIVATE brakelab_config PkgConfig::BRAKELAB_BULLET
  benchmark::benchmark)
target_compile_definitions(brakelab_bench PRIVATE BRAKELAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(BRAKELAB_RENDER)
  add_executable(brakelab_render_bench render_bench.cc)
  target_link_libraries(brakelab_render_bench PRIVATE brakelab_app_render brakelab_config
                        brakelab_render benchmark::benchmark)
  target_compile_definitions(brakelab_render_bench PRIVATE
                             BRAKELAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
