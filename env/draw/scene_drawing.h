#pragma once
// A data-only description of one top-down frame: what to draw, in scene coordinates (metres),
// with no colours, pixels or GL. describe_scene() builds it from the engine's state; planners
// append overlays (plans, predictions, CEM samples) as plain point lists; render/ draws it.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "env/core/geometry.h"
#include "env/env_state.h"
#include "env/road_graph.h"
#include "env/scenario.h"

namespace imapsim {

struct RoadDrawing {
  RoadType type = RoadType::kLane;
  std::vector<Vec2> points_m;  // as in the road graph; one point for stop signs
};

struct AgentDrawing {
  OrientedBox box;
  std::int64_t track_id = -1;
  AgentType type = AgentType::kVehicle;
  std::string role;        // controller name: "imap", "log_replay", "constant_velocity", "idm", ...
  bool is_ego = false;     // drawn in the ego colour whatever its role
  bool collided = false;
  bool offroad = false;
};

enum class OverlayKind : std::uint8_t { kEgoPlan = 0, kPrediction, kCemSample, kGroundTruth };

struct TrajectoryOverlay {
  OverlayKind kind = OverlayKind::kPrediction;
  std::vector<Vec2> points_m;           // in drawing order, scene frame
  std::optional<std::int64_t> track_id;  // agent it belongs to, when any
};

// One traffic light at the drawn step: where its lane stops and what it shows then.
struct TrafficLightDrawing {
  std::int64_t lane_id = -1;
  Vec2 stop_point_m;
  SignalState state = SignalState::kUnknown;  // also for steps the log did not observe
};

struct SceneDrawing {
  std::vector<RoadDrawing> roads;
  std::vector<AgentDrawing> agents;      // drawn in order: later ones on top
  std::vector<TrajectoryOverlay> overlays;
  std::vector<TrafficLightDrawing> traffic_lights;  // every light of the scenario, any state
  double time_s = 0.0;                   // printed in the frame
  // Camera hints: where the ego is, for a camera that follows it.
  std::optional<Vec2> ego_position_m;
  double ego_heading_rad = 0.0;
};

// The frame for `state`: every road polyline, every present agent with its role
// (roles[i] for track i; empty span or empty string -> "unknown") and flags, the ego
// (ego_index, -1 for none) flagged and drawn last, every traffic light in its state at
// state.step (traffic_lights_at). time_s = state.step * scenario.dt_s
// (log time); callers showing episode time overwrite it. Throws Error when roles is neither
// empty nor one per track, or state has a different agent count than the scenario.
SceneDrawing describe_scene(const Scenario& scenario, const EnvState& state,
                            std::span<const std::string> roles, int ego_index);

// The frame of the scenario's log at `step`: the agents valid at that step, all with role
// "log_replay", the scenario's ego flagged, the traffic lights at `step`. Throws Error when step is outside [0, num_steps).
SceneDrawing describe_log_step(const Scenario& scenario, int step);

// Every light of the scenario with its state at `step`, in scenario order. A step outside a
// light's state vector (negative, or past its end: episodes may outlast the log) reads as
// kUnknown rather than failing, so drawing never depends on how long the log is.
std::vector<TrafficLightDrawing> traffic_lights_at(const Scenario& scenario, int step);

// The logged future of track `track_index` from `from_step` (inclusive) over at most
// `num_steps` valid steps, as a kGroundTruth overlay. Empty points when none is valid.
TrajectoryOverlay log_future_overlay(const Scenario& scenario, int track_index, int from_step,
                                     int num_steps);

// The box of a track's logged pose at `step` (contract: valid there).
OrientedBox log_box(const Track& track, int step);

}  // namespace imapsim
