brakelab_test(regulation_test SOURCES adhesion_test.cc criteria_test.cc sine_with_dwell_test.cc step_steer_test.cc
  LIBS brakelab_regulation)
