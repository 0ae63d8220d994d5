# env/: the engine. Sub-libraries keep third-party wrappers (FCL, Box2D) in their own targets.
imapsim_library(imapsim_env_core
  SOURCES core/error.cc road_graph.cc scenario.cc dynamics.cc)

add_subdirectory(io)
add_subdirectory(collision)
add_subdirectory(sensors)
