# agents/: controllers that drive agents from a read-only WorldView. agents/imap and
# agents/sampp (LibTorch) are separate libraries that register themselves with the registry.
imapsim_library(imapsim_agents
  SOURCES registry.cc log_replay.cc constant_velocity.cc idm.cc hard_brake.cc
  PUBLIC_DEPS imapsim_env_core)

# EpisodeRunner: an Env run with the controllers its config assigns (and agents driven from
# outside), used by the command line, the evaluations and the Python package.
imapsim_library(imapsim_episode
  SOURCES episode_runner.cc
  PUBLIC_DEPS imapsim_env imapsim_agents)

add_subdirectory(imap)
add_subdirectory(sampp)
