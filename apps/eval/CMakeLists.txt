# apps/eval: the prediction table of `imapsim eval prediction` (scoring, bootstrap, predictors).
imapsim_library(imapsim_prediction_eval
  SOURCES prediction_metrics.cc predictors.cc prediction_eval.cc
  PUBLIC_DEPS imapsim_imap nlohmann_json::nlohmann_json)
if(TARGET imapsim_sampp)
  target_link_libraries(imapsim_prediction_eval PRIVATE imapsim_sampp)
  target_compile_definitions(imapsim_prediction_eval PRIVATE IMAPSIM_HAVE_SAMPP=1)
endif()

# The planner benchmark of `imapsim eval planning` (closed-loop episodes, task success).
if(TARGET imapsim_planners)
  imapsim_library(imapsim_planning_eval
    SOURCES planning_eval.cc
    PUBLIC_DEPS imapsim_planners imapsim_app_support nlohmann_json::nlohmann_json)
endif()

# The 8 s closed-loop table of `imapsim eval closed-loop` (collision, offroad, ADE/FDE).
imapsim_library(imapsim_closed_loop_eval
  SOURCES closed_loop_eval.cc
  PUBLIC_DEPS imapsim_app_support nlohmann_json::nlohmann_json)
