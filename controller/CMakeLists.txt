# controller/: slip controllers and observers. No Bullet, no I/O (DESIGN §1).
add_library(brakelab_controller basic_controllers.cc actuator.cc control_loop.cc)
target_include_directories(brakelab_controller PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(brakelab_controller PUBLIC Eigen3::Eigen)
