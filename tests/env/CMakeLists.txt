imapsim_test(env_core_test
  SOURCES dynamics_test.cc scenario_test.cc road_graph_test.cc polyline_test.cc lane_successors_test.cc
  DEPS imapsim_env_core)

imapsim_test(env_test
  SOURCES env_config_test.cc observation_test.cc env_api_test.cc env_episode_test.cc scene_model_test.cc
  DEPS imapsim_env)
# The observation kernels chosen through the environment (read once per process, so a process of
# its own), and the observation tests on the portable loops.
add_test(NAME ObservationKernels.PortableThroughImapsimKernels
         COMMAND env_test --gtest_filter=Observation.*)
set_tests_properties(ObservationKernels.PortableThroughImapsimKernels PROPERTIES
                     ENVIRONMENT "IMAPSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR};IMAPSIM_KERNELS=portable")
