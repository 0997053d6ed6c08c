# vehicle/: the vehicles' definitions, the plant seams and the analytic reference plants, with the
# driver, steering and powertrain. No Bullet, no I/O.
add_library(brakelab_vehicle brake_disturbance.cc quarter_car_def.cc car_def.cc body_modes.cc
  steering.cc analytic_plant.cc double_track_plant.cc driver.cc powertrain.cc)
target_include_directories(brakelab_vehicle PUBLIC $<BUILD_INTERFACE:${BRAKELAB_INCLUDE_DIR}>)
target_link_libraries(brakelab_vehicle PUBLIC brakelab_tire brakelab_controller)
brakelab_package_library(brakelab_vehicle vehicle)
