# tire/: tire-road friction: the curves, the combined-slip force, relaxation and the road. No
# Bullet, no I/O.
add_library(brakelab_tire tire_model.cc burckhardt_tire.cc tabulated_tire.cc road.cc
  pacejka_tire.cc relaxation.cc)
target_include_directories(brakelab_tire PUBLIC $<BUILD_INTERFACE:${BRAKELAB_INCLUDE_DIR}>)
target_link_libraries(brakelab_tire PUBLIC brakelab_common)
brakelab_package_library(brakelab_tire tire)
