brakelab_test(controller_test SOURCES absmc_test.cc axle_strategy_test.cc actuator_test.cc
  hydraulic_modulator_test.cc rule_based_test.cc control_loop_test.cc slip_test.cc
  observer_test.cc sensors_test.cc wheel_observer_test.cc wheel_load_estimator_test.cc esc_test.cc
  LIBS brakelab_controller)
