imapsim_test(range_sensor_test
  SOURCES range_sensor_test.cc
  DEPS imapsim_range_sensor)
