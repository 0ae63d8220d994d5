# Collision checks (FCL 0.7 behind collision_checker.h; FCL links ccd itself).
find_package(fcl 0.7 REQUIRED)
imapsim_library(imapsim_collision
  SOURCES collision_checker.cc
  PUBLIC_DEPS imapsim_env_core
  PRIVATE_DEPS fcl)
