brakelab_test(tire_test SOURCES burckhardt_tire_test.cc tabulated_tire_test.cc road_test.cc
  LIBS brakelab_tire)
