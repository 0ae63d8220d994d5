# An intersection with traffic lights and no WOMD metadata (the ego comes from the documented
# centroid rule). Nearby vehicles drive at constant velocity, the ego log-replays: a quick way to
# see how far a non-reactive baseline drifts from the log.
name: traffic_lights
scene: womd/tfrecord-00015-of-00150_a898cbc905050656.json.gz
start_step: 10
episode_steps: 80
agents:
  ego: log_replay
  others: {controller: constant_velocity, radius_m: 40, types: [vehicle, cyclist]}
  rest: log_replay
termination: {collision: false}
