imapsim_test(collision_checker_test
  SOURCES collision_checker_test.cc
  DEPS imapsim_collision)
