# plugin/: the Bullet side. The only folder that includes Bullet (docs/design.md §1).
add_library(brakelab_plugin bullet_wheel.cc bullet_quarter_car.cc bullet_car.cc bullet_plant.cc
  bullet_car_plant.cc bullet_world.cc)
target_include_directories(brakelab_plugin PUBLIC $<BUILD_INTERFACE:${BRAKELAB_INCLUDE_DIR}>)
target_link_libraries(brakelab_plugin PUBLIC brakelab_vehicle PkgConfig::BRAKELAB_BULLET)
brakelab_package_library(brakelab_plugin plugin)
