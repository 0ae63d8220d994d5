# CommonRoad XML reader. expat (Debian libexpat1-dev, found by CMake's FindEXPAT) stays inside
# commonroad_reader.cc; commonroad_reader.cc says why expat.
find_package(EXPAT REQUIRED)

imapsim_library(imapsim_commonroad
  SOURCES commonroad_reader.cc commonroad_map.cc commonroad_xml.cc
  PUBLIC_DEPS imapsim_env_core
  PRIVATE_DEPS EXPAT::EXPAT)
if(IMAPSIM_FUZZ)
  # Coverage feedback for libFuzzer (tests/env/io/commonroad/commonroad_fuzz.cc).
  target_compile_options(imapsim_commonroad PRIVATE -fsanitize=fuzzer-no-link)
endif()
