# Tests of env/io/commonroad (the CommonRoad XML reader); the real-data ones read
# $IMAPSIM_DATA/commonroad/ngsim and fail when it is missing.
imapsim_test(commonroad_test
  SOURCES commonroad_xml_test.cc commonroad_errors_test.cc commonroad_fuzz_smoke_test.cc
  DEPS imapsim_commonroad)

# Through the loader registry, and on the real NGSIM scenes.
imapsim_test(commonroad_io_test
  SOURCES commonroad_registry_test.cc commonroad_data_test.cc
  DEPS imapsim_io nlohmann_json::nlohmann_json ZLIB::ZLIB)

# Downstream: Env log replay and a rendered frame.
imapsim_test(commonroad_scene_test
  SOURCES commonroad_scene_test.cc ${PROJECT_SOURCE_DIR}/render/lsan_suppressions.cc
  DEPS imapsim_env imapsim_render)

if(IMAPSIM_FUZZ)
  add_executable(commonroad_fuzz commonroad_fuzz.cc)
  target_link_libraries(commonroad_fuzz PRIVATE imapsim_commonroad)
  target_compile_options(commonroad_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(commonroad_fuzz PRIVATE -fsanitize=fuzzer)
  imapsim_target_defaults(commonroad_fuzz)
endif()
