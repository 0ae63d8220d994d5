# The imapsim command line. Each subcommand is one cmd_<name>.cc (see apps/commands.h).
set(IMAPSIM_APP_SOURCES main.cc)

add_subdirectory(eval)

# Shared by the subcommands and by tests/apps.
imapsim_library(imapsim_app_support
  SOURCES episode_runner.cc metrics_report.cc progress_bar.cc
  PUBLIC_DEPS imapsim_env imapsim_agents
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

foreach(cmd cmd_run.cc cmd_validate.cc cmd_render.cc)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${cmd})
    list(APPEND IMAPSIM_APP_SOURCES ${cmd})
  endif()
endforeach()
add_executable(imapsim ${IMAPSIM_APP_SOURCES})
target_include_directories(imapsim PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(imapsim PRIVATE imapsim_app_support imapsim_env_core CLI11::CLI11)
# imapsim render: the OSMesa renderer and the scene loader.
target_link_libraries(imapsim PRIVATE imapsim_render imapsim_io)
# imapsim train: the IMAP trainer (LibTorch, agents/imap).
target_sources(imapsim PRIVATE cmd_train.cc cmd_eval.cc cmd_eval_closed_loop.cc cmd_bench.cc)
target_link_libraries(imapsim PRIVATE imapsim_imap imapsim_prediction_eval imapsim_closed_loop_eval
  nlohmann_json::nlohmann_json)
imapsim_target_defaults(imapsim)
# SAMPP baseline (agents/sampp) for train/eval, when that library is built.
if(TARGET imapsim_sampp)
  target_link_libraries(imapsim PRIVATE imapsim_sampp)
  target_compile_definitions(imapsim PRIVATE IMAPSIM_HAVE_SAMPP=1)
endif()
# The ego planners as controllers (ilf_mpc, ibr_mpc, mpc) and `imapsim eval planning`.
if(TARGET imapsim_planners)
  target_sources(imapsim PRIVATE cmd_eval_planning.cc)
  target_link_libraries(imapsim PRIVATE imapsim_planners imapsim_planning_eval)
  target_compile_definitions(imapsim PRIVATE IMAPSIM_HAVE_PLANNERS=1)
endif()
