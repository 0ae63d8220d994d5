imapsim_test(agents_test
  SOURCES registry_test.cc log_replay_test.cc constant_velocity_test.cc idm_test.cc hard_brake_test.cc
  DEPS imapsim_agents)

imapsim_test(episode_runner_test
  SOURCES episode_runner_test.cc
  DEPS imapsim_episode)

add_subdirectory(imap)
add_subdirectory(sampp)

# IDM on real WOMD scenes.
imapsim_test(agents_womd_test
  SOURCES idm_womd_test.cc
  DEPS imapsim_agents imapsim_io)
