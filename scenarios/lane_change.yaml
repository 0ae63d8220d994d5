# Lane change into a gap (paper section 5.2, Fig. 3 middle): WOMD train/ scene 246 of shard 132,
# embedded in womd/ (see womd/README.md), the same road as default.yaml. At step 10 the ego (the
# SDC, track 2607) drives at 19.5 m/s in the middle of three same-direction lanes (centre lines at
# lateral offsets -3.5, +0.2, +3.5 m in the ego frame). The left lane holds a gap: track 1054
# 10.6 m behind the ego at 19.5 m/s and track 1053 11.1 m ahead at 19.0 m/s (then 1055 at +33 m
# and 1058 at -41 m); 1057 closes from 39 m behind in the ego's lane at 25 m/s (in the log it
# passes on the right). 7 other vehicles in all within 50 m, 2 of them oncoming.
# Task: ILF-MPC moves the ego into the left lane, between 1054 and 1053, with the paper's reward:
# proximity to the others (-1/d), terminal heading of the target lane, action regularisation and
# the orthogonal distance to the target lane (the lane through (10, 3.5) in the scene frame,
# chained forward: straight, y = 3.0..3.5 m up to x = 300 m). The vehicles within 50 m are driven by
# the +Map IMAP policy (models/imap_map.pt; the planner's predictor is the same model, so it
# plans with the others' reactions); everything else log-replays.
# Reduced real-time setting (paper: 5 s horizon, 128 samples, 30 iterations) so that the README
# demo runs in about a minute on 2 cores; compare IBR-MPC by setting controller: ibr_mpc.
name: lane_change
scene: womd/tfrecord-00132-of-00150_246.json.gz
start_step: 10
episode_steps: 60
agents:
  ego:
    controller: ilf_mpc
    params:
      predictor: imap
      model: ../models/imap_map.pt
      horizon: 30
      samples: 64
      elites: 8
      iterations: 10
      cem_iterations: 1
      replan_every: 2
      max_agents: 8
      reference: lane
      lane_x: 10.0
      lane_y: 3.5
      target_heading: reference
      # planner reward weights (planners/reward.h), as flat reward.<term> keys
      reward.proximity: 1.0
      reward.heading: 1.0
      reward.accel: 0.05
      reward.yaw_rate: 0.5
      reward.lane: 0.5
      reward.collision: 100
      reward.offroad: 10
      reward.speed: 0.0
      reward.adversarial_speed: 0.0
      reward.min_distance_m: 1.0
  others: {controller: imap, params: {model: ../models/imap_map.pt}, radius_m: 50, types: [vehicle]}
  rest: log_replay
rewards: {progress: 1.0, collision: -10.0, offroad: -5.0, action_l2: -0.01}
termination: {collision: true, offroad: false}
