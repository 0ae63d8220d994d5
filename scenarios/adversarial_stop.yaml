# Adversarial stopping (paper section 5.2, Fig. 3 right: "stopping another car"): the scene and
# lane change of lane_change.yaml (WOMD train/ scene 246 of shard 132, embedded in womd/), with
# the paper's adversarial term -v of a target agent added to the ego's reward, so that ILF-MPC,
# which sees through its IMAP predictor how the others react to its plan, learns to slow that car
# down: merge in front of it and brake.
# Target: track 1054, 10.6 m behind the ego in the left (target) lane at 19.5 m/s at step 10:
# the vehicle the ego can cut in front of (WOMD also lists it in objects_of_interest). Chosen by
#   python3 scenarios/planning/select_planning_scenes.py --target scenarios/womd/tfrecord-00132-of-00150_246.json.gz --steps 80
# (rule: a moving same-direction vehicle in a lane next to the ego's, 0-25 m behind it, valid
# over the episode; else the vehicle behind in the ego's lane, here 1057 at 39 m).
# The vehicles within 50 m are driven by the +Map IMAP policy (models/imap_map.pt), the same
# model as the planner's predictor; everything else log-replays. Compared with lane_change.yaml:
# a 4 s horizon (the target's braking must show inside the plan; the paper notes that 5 s was
# too short for a full stop) and an 8 s episode. Set adversarial_speed to 0 to get the plain
# lane change back.
name: adversarial_stop
scene: womd/tfrecord-00132-of-00150_246.json.gz
start_step: 10
episode_steps: 80
agents:
  ego:
    controller: ilf_mpc
    params:
      predictor: imap
      model: ../models/imap_map.pt
      horizon: 40
      samples: 64
      elites: 8
      iterations: 10
      replan_every: 2
      max_agents: 8
      reference: lane
      lane_x: 10.0
      lane_y: 3.5
      target_heading: reference
      adversarial_target: 1054
      # planner reward weights (planners/reward.h), as flat reward.<term> keys
      reward.proximity: 1.0
      reward.heading: 1.0
      reward.accel: 0.05
      reward.yaw_rate: 0.5
      reward.lane: 0.5
      reward.collision: 100
      reward.offroad: 10
      reward.speed: 0.0
      reward.adversarial_speed: 1.0
      reward.min_distance_m: 1.0
  others: {controller: imap, params: {model: ../models/imap_map.pt}, radius_m: 50, types: [vehicle]}
  rest: log_replay
rewards: {progress: 1.0, collision: -10.0, offroad: -5.0, action_l2: -0.01}
termination: {collision: true, offroad: false}
