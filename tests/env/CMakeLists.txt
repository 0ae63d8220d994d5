imapsim_test(env_core_test
  SOURCES dynamics_test.cc scenario_test.cc road_graph_test.cc
  DEPS imapsim_env_core)
