# Tests of planners/.
imapsim_test(planners_core_test
  SOURCES cem_test.cc reference_guess_test.cc tensor_geometry_test.cc edge_field_test.cc reward_test.cc road_tensors_test.cc reference_path_test.cc
  DEPS imapsim_planners)
imapsim_torch_pch(planners_core_test)
imapsim_test(planners_mpc_test
  SOURCES predictor_test.cc mpc_test.cc
  DEPS imapsim_planners)
imapsim_torch_pch(planners_mpc_test)
# The planners as Env controllers (synthetic road and the embedded default scene).
imapsim_test(planners_controller_test
  SOURCES planner_controller_test.cc
  DEPS imapsim_planners imapsim_env)
# Real WOMD scenes (../shared/data; the test fails when the data is missing).
imapsim_test(planners_womd_test
  SOURCES womd_planning_test.cc
  DEPS imapsim_planners)
