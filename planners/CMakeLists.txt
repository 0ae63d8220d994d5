# planners/: ego planners on top of the IMAP policy (DESIGN section 5): CEM, the reward, ILF-MPC
# and IBR-MPC, playing against any predictor of learning/'s registry (IMAP-reactive, constant
# velocity, log replay, SAMPP*(plan)). Depends on env/,
# learning/ (scene tensors, the unicycle; LibTorch) and agents/imap; nothing above.
imapsim_library(imapsim_planners
  SOURCES cem.cc tensor_geometry.cc edge_field.cc reward.cc ego_rollout.cc road_tensors.cc
          planner.cc ilf_mpc.cc ibr_mpc.cc reference_path.cc reference_guess.cc planner_tables.cc planning_scene_builder.cc
          planner_controller.cc
  PUBLIC_DEPS imapsim_learning imapsim_imap imapsim_sampp imapsim_agents imapsim_env_core)
imapsim_torch_pch(imapsim_planners)
