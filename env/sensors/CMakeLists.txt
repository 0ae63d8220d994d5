# Sensors. Range sensor: Box2D 2.4 behind range_sensor.h (Debian's config: box2d::box2d).
find_package(box2d 2.4 REQUIRED)
imapsim_library(imapsim_range_sensor
  SOURCES range_sensor.cc
  PUBLIC_DEPS imapsim_env_core
  PRIVATE_DEPS box2d::box2d)
