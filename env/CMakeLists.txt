# env/: the engine. Sub-libraries keep third-party wrappers (FCL, Box2D) in their own targets.
imapsim_library(imapsim_env_core
  SOURCES core/error.cc core/data_path.cc core/polyline.cc road_graph.cc lane_successors.cc scenario.cc dynamics.cc)

foreach(dir io io/womd_tfrecord io/lyft_zarr io/commonroad collision sensors draw)
  add_subdirectory(${dir})
endforeach()

# The episode engine on top of the loaders and the collision checker.
imapsim_library(imapsim_env
  SOURCES agent_assignment.cc env.cc env_config.cc scene_model.cc step.cc step_workspace.cc metrics.cc observation.cc observation_kernels.cc state_hash.cc
  PUBLIC_DEPS imapsim_env_core imapsim_io imapsim_collision imapsim_range_sensor imapsim_draw
  PRIVATE_DEPS yaml-cpp)
