# sim/: the run loops over a plant and its control loops, and the metrics. No Bullet, no I/O (the
# trace goes to a caller's sink).
add_library(brakelab_sim run.cc car_run.cc metrics.cc)
target_include_directories(brakelab_sim PUBLIC $<BUILD_INTERFACE:${BRAKELAB_INCLUDE_DIR}>)
target_link_libraries(brakelab_sim PUBLIC brakelab_vehicle brakelab_controller)
brakelab_package_library(brakelab_sim sim)
