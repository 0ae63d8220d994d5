imapsim_test(apps_test
  SOURCES cli_test.cc
  DEPS imapsim_app_support imapsim_render nlohmann_json::nlohmann_json)
# The CLI tests run the real binary.
add_dependencies(apps_test imapsim)
target_compile_definitions(apps_test PRIVATE IMAPSIM_BINARY="$<TARGET_FILE:imapsim>")

# The prediction table (apps/eval): scoring, bootstrap, predictors on real scenes.
imapsim_test(prediction_eval_test
  SOURCES prediction_eval_test.cc
  DEPS imapsim_prediction_eval)

# The 8 s closed-loop table (apps/eval/closed_loop_eval) on synthetic roads.
imapsim_test(closed_loop_eval_test
  SOURCES closed_loop_eval_test.cc
  DEPS imapsim_closed_loop_eval)

# The Waymo Sim Agents metric (apps/eval/sim_agents_*): features, estimators, shards, real scenes.
imapsim_test(sim_agents_test
  SOURCES sim_agents_test.cc
  DEPS imapsim_sim_agents_eval imapsim_io)

# Several imapsim processes on loopback (learning/distributed.h): training ranks against one
# process, the sim-agents table over ranks, dead and mismatched ranks.
imapsim_test(distributed_test
  SOURCES distributed_test.cc
  DEPS imapsim_imap)
add_dependencies(distributed_test imapsim)
target_compile_definitions(distributed_test PRIVATE IMAPSIM_BINARY="$<TARGET_FILE:imapsim>")
imapsim_torch_pch(distributed_test)
