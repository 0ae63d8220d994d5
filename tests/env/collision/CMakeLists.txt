imapsim_test(collision_checker_test
  SOURCES collision_checker_test.cc
  DEPS imapsim_collision)

# Real data: WOMD validation scenes against the brute-force reference.
imapsim_test(collision_womd_test
  SOURCES collision_womd_test.cc
  DEPS imapsim_collision imapsim_io)
