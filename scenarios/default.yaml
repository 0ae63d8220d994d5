# The default demo: a three-lane WOMD road (train/ scene 246 of shard 132, see womd/README.md).
# The ego follows its lane with IDM; the vehicles within 50 m are driven by the shipped +Map IMAP
# policy (models/imap_map.pt, see models/README.md; paths are relative to this file); everything
# else log-replays.
name: default
scene: womd/tfrecord-00132-of-00150_246.json.gz
start_step: 10
episode_steps: 80
agents:
  ego: {controller: idm}
  others: {controller: imap, params: {model: ../models/imap_map.pt}, radius_m: 50, types: [vehicle]}
  rest: log_replay
rewards: {progress: 1.0, collision: -10.0, offroad: -5.0, action_l2: -0.01}
termination: {collision: true, offroad: false}
