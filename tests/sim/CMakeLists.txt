brakelab_test(sim_test SOURCES braking_session_test.cc run_test.cc driving_test.cc
  brake_activity_test.cc slip_dynamics_test.cc
  LIBS brakelab_plugin brakelab_sim)  # the braking fixture runs both plants
