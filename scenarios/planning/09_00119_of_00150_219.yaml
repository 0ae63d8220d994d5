# Planning episode 09 of the route-following benchmark (scenarios/planning/README.md):
# WOMD val/ scene tfrecord-00119-of-00150_219 (right turn).
# At step 10 the ego (the SDC, track 1637) drives at 4.3 m/s; 3 other vehicles move
# within 50 m of it (8 vehicles there in all, every one driven by IMAP). Over the 6 s
# episode the log covers 22 m of its route (mean 3.7 m/s, heading change -67 deg).
# Task: re-plan the SDC in closed loop with ILF-MPC so that it follows its logged route
# (lane term on the route, terminal heading of the route, speed held near the logged mean) while
# the vehicles within 50 m react to it through the +Map IMAP policy (models/imap_map.pt);
# everything else log-replays. Reduced real-time planner setting (3 s horizon, 64 samples).
# The scene is read from the shared data ($IMAPSIM_DATA, default ../shared/data), not copied.
# Chosen by scenarios/planning/select_planning_scenes.py (place 9 in its order; rule there).
name: planning_09_00119_of_00150_219
scene: $IMAPSIM_DATA/womd/val/tfrecord-00119-of-00150_219.json.gz
start_step: 10
episode_steps: 60
agents:
  ego:
    controller: ilf_mpc
    params:
      predictor: imap
      model: ../../models/imap_map.pt
      horizon: 30
      samples: 64
      elites: 8
      iterations: 10
      replan_every: 2
      max_agents: 8
      reference: route
      target_heading: reference
      target_speed_mps: 3.7
      # planner reward weights (planners/reward.h), as flat reward.<term> keys
      reward.proximity: 1.0
      reward.heading: 1.0
      reward.accel: 0.05
      reward.yaw_rate: 0.5
      reward.lane: 0.5
      reward.collision: 100
      reward.offroad: 10
      reward.speed: 0.02
      reward.adversarial_speed: 0.0
      reward.min_distance_m: 1.0
  others: {controller: imap, params: {model: ../../models/imap_map.pt}, radius_m: 50, types: [vehicle]}
  rest: log_replay
rewards: {progress: 1.0, collision: -10.0, offroad: -5.0, action_l2: -0.01}
termination: {collision: true, offroad: false}
