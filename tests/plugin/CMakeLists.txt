brakelab_test(plugin_test SOURCES bullet_vs_analytic_test.cc bullet_invariants_test.cc
  bullet_quarter_car_test.cc bullet_wheel_test.cc bullet_car_test.cc bullet_car_body_test.cc
  abs_closed_loop_test.cc locked_slip_test.cc bullet_car_driving_test.cc
  LIBS brakelab_plugin brakelab_sim)
target_include_directories(plugin_test PRIVATE ${BRAKELAB_INCLUDE_DIR})
