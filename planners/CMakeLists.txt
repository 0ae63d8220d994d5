# planners/: ego planners on top of the IMAP policy (DESIGN section 5): CEM, the reward, the
# predictors (IMAP-reactive, constant velocity, log replay), ILF-MPC and IBR-MPC. Depends on env/,
# learning/ (scene tensors, the unicycle; LibTorch) and agents/imap; nothing above.
imapsim_library(imapsim_planners
  SOURCES cem.cc tensor_geometry.cc edge_field.cc reward.cc ego_rollout.cc road_tensors.cc
          imap_predictor.cc constant_velocity_predictor.cc log_replay_predictor.cc
          planner.cc ilf_mpc.cc ibr_mpc.cc reference_path.cc reference_guess.cc planner_tables.cc planning_scene_builder.cc
          sampp_plan_predictor.cc planner_controller.cc
  PUBLIC_DEPS imapsim_learning imapsim_imap imapsim_sampp imapsim_agents imapsim_env_core)
imapsim_torch_pch(imapsim_planners)
