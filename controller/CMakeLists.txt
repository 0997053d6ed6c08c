# controller/: slip controllers and observers. No Bullet, no I/O (docs/design.md §1).
add_library(brakelab_controller basic_controllers.cc actuator.cc hydraulic_modulator.cc
  control_loop.cc slip_reference.cc nominal_model.cc slip_rate_estimator.cc
  disturbance_observer.cc absmc.cc baselines.cc rule_based.cc axle_strategy.cc sensors.cc
  speed_estimator.cc surface_identifier.cc wheel_load_estimator.cc wheel_observer.cc esc.cc)
target_include_directories(brakelab_controller PUBLIC
  $<BUILD_INTERFACE:${BRAKELAB_INCLUDE_DIR}>)
target_link_libraries(brakelab_controller PUBLIC brakelab_common Eigen3::Eigen)
brakelab_package_library(brakelab_controller controller)
