brakelab_test(core_test SOURCES analytic_plant_test.cc body_modes_test.cc braking_session_test.cc
  car_def_test.cc double_track_plant_test.cc run_test.cc driving_test.cc
  friction_brake_test.cc brake_activity_test.cc
  slip_dynamics_test.cc
  LIBS brakelab_plugin)
target_include_directories(core_test PRIVATE ${BRAKELAB_INCLUDE_DIR})
