# apps/eval: the prediction table of `imapsim eval prediction` (scoring, bootstrap, predictors).
imapsim_library(imapsim_prediction_eval
  SOURCES prediction_metrics.cc predictors.cc prediction_eval.cc
  PUBLIC_DEPS imapsim_learning imapsim_imap nlohmann_json::nlohmann_json
  PRIVATE_DEPS imapsim_sampp)
imapsim_torch_pch(imapsim_prediction_eval)

# The planner benchmark of `imapsim eval planning` (closed-loop episodes, task success, the
# episode journal that lets an interrupted run resume).
imapsim_library(imapsim_planning_eval
  SOURCES planning_eval.cc planning_journal.cc
  PUBLIC_DEPS imapsim_planners imapsim_app_support nlohmann_json::nlohmann_json
  PRIVATE_DEPS imapsim_render)

# The 8 s closed-loop table of `imapsim eval closed-loop` (collision, offroad, ADE/FDE).
imapsim_library(imapsim_closed_loop_eval
  SOURCES closed_loop_eval.cc
  PUBLIC_DEPS imapsim_app_support nlohmann_json::nlohmann_json)

# The Waymo Sim Agents realism table of `imapsim eval sim-agents` (features, estimators, rollouts,
# shards, chart). No LibTorch: the learned controllers come in through the registry.
imapsim_library(imapsim_sim_agents_eval
  SOURCES sim_agents_features.cc sim_agents_score.cc sim_agents_eval.cc sim_agents_chart.cc
  PUBLIC_DEPS imapsim_episode imapsim_render nlohmann_json::nlohmann_json
  PRIVATE_DEPS imapsim_collision)
