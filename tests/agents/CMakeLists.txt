imapsim_test(agents_test
  SOURCES registry_test.cc log_replay_test.cc constant_velocity_test.cc idm_test.cc
  DEPS imapsim_agents)
