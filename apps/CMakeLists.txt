# The imapsim command line. Each subcommand is one cmd_<name>.cc (see apps/commands.h).

add_subdirectory(eval)

# Shared by the subcommands and by tests/apps.
imapsim_library(imapsim_app_support
  SOURCES metrics_report.cc progress_bar.cc
  PUBLIC_DEPS imapsim_episode
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

add_executable(imapsim main.cc cmd_run.cc cmd_validate.cc cmd_render.cc cmd_train.cc cmd_eval.cc
  cmd_eval_closed_loop.cc cmd_eval_planning.cc cmd_eval_sim_agents.cc cmd_bench.cc)
target_include_directories(imapsim PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(imapsim PRIVATE imapsim_app_support imapsim_env_core CLI11::CLI11)
# Sanitizer builds: LeakSanitizer must not fail the program over OSMesa's own per-context records
# (render/lsan_suppressions.cc says what they are); the tests that render link the same hook.
if(IMAPSIM_SANITIZE)
  target_sources(imapsim PRIVATE ${PROJECT_SOURCE_DIR}/render/lsan_suppressions.cc)
endif()
# imapsim render: the OSMesa renderer and the scene loader.
target_link_libraries(imapsim PRIVATE imapsim_render imapsim_io)
# train / eval / bench: the IMAP and SAMPP trainers (LibTorch), the evaluations, the ego planners
# as controllers (ilf_mpc, ibr_mpc, mpc).
target_link_libraries(imapsim PRIVATE imapsim_imap imapsim_sampp imapsim_planners imapsim_prediction_eval
  imapsim_closed_loop_eval imapsim_planning_eval imapsim_sim_agents_eval nlohmann_json::nlohmann_json)
imapsim_target_defaults(imapsim)
imapsim_torch_pch(imapsim)
# The subcommands that drive episodes, load and draw scenes include no LibTorch header
# (controllers register through agents/imap/imap_registration.h and
# planners/planner_registration.h), so they skip loading the LibTorch PCH.
set_source_files_properties(main.cc cmd_run.cc cmd_validate.cc cmd_render.cc PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
