brakelab_test(vehicle_test SOURCES analytic_plant_test.cc body_modes_test.cc car_def_test.cc
  double_track_plant_test.cc friction_brake_test.cc
  LIBS brakelab_plugin brakelab_sim)  # the braking fixture runs both plants
