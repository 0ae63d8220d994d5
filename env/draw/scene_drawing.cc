#include "env/draw/scene_drawing.h"

#include <cmath>

#include "env/core/error.h"

namespace imapsim {

namespace {

std::vector<RoadDrawing> describe_roads(const RoadGraph& graph) {
  std::vector<RoadDrawing> roads;
  roads.reserve(graph.size());
  for (const Polyline& p : graph.polylines()) roads.push_back({p.type, p.points_m});
  return roads;
}

OrientedBox box_of(const AgentState& s, const Track& t) {
  OrientedBox b;
  b.center_m = s.position();
  b.cos_heading = s.cos_heading;
  b.sin_heading = s.sin_heading;
  b.length_m = t.length_m;
  b.width_m = t.width_m;
  return b;
}

}  // namespace

OrientedBox log_box(const Track& track, int step) {
  IMAPSIM_CHECK(track.valid_at(step), "track ", track.id, " is not valid at step ", step);
  const double h = track.heading_rad[step];
  OrientedBox b;
  b.center_m = track.position_m[step];
  b.cos_heading = std::cos(h);
  b.sin_heading = std::sin(h);
  b.length_m = track.length_m;
  b.width_m = track.width_m;
  return b;
}

SceneDrawing describe_scene(const Scenario& scenario, const EnvState& state,
                            std::span<const std::string> roles, int ego_index) {
  const std::size_t n = scenario.tracks.size();
  if (!roles.empty() && roles.size() != n)
    IMAPSIM_FAIL(scenario.source, ": describe_scene got ", roles.size(), " roles for ", n, " tracks");
  if (state.agents.size() != n)
    IMAPSIM_FAIL(scenario.source, ": describe_scene got a state with ", state.agents.size(),
                 " agents for ", n, " tracks");
  if (ego_index < -1 || ego_index >= static_cast<int>(n))
    IMAPSIM_FAIL(scenario.source, ": describe_scene ego index ", ego_index, " outside [-1, ", n, ")");

  SceneDrawing d;
  d.roads = describe_roads(scenario.road_graph);
  d.time_s = state.step * scenario.dt_s;
  auto flag = [](const std::vector<std::uint8_t>& v, std::size_t i) { return i < v.size() && v[i]; };
  std::optional<AgentDrawing> ego;
  for (std::size_t i = 0; i < n; ++i) {
    if (!state.present.empty() && !flag(state.present, i)) continue;
    const Track& t = scenario.tracks[i];
    AgentDrawing a;
    a.box = box_of(state.agents[i], t);
    a.track_id = t.id;
    a.type = t.type;
    a.role = roles.empty() || roles[i].empty() ? "unknown" : roles[i];
    a.collided = flag(state.collided, i);
    a.offroad = flag(state.offroad, i);
    if (static_cast<int>(i) == ego_index) {
      a.is_ego = true;
      ego = a;
      d.ego_position_m = a.box.center_m;
      d.ego_heading_rad = state.agents[i].heading_rad();
    } else {
      d.agents.push_back(std::move(a));
    }
  }
  if (ego) d.agents.push_back(std::move(*ego));
  d.traffic_lights = traffic_lights_at(scenario, state.step);
  return d;
}

SceneDrawing describe_log_step(const Scenario& scenario, int step) {
  if (step < 0 || step >= scenario.num_steps)
    IMAPSIM_FAIL(scenario.source, ": step ", step, " is outside the log [0, ", scenario.num_steps, ")");
  EnvState state;
  state.step = step;
  const std::size_t n = scenario.tracks.size();
  state.agents.resize(n);
  state.present.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Track& t = scenario.tracks[i];
    if (!t.valid_at(step)) continue;
    state.present[i] = 1;
    state.agents[i] = AgentState::from_pose(t.position_m[step], t.heading_rad[step],
                                            t.velocity_mps[step].norm());
  }
  const int ego = scenario.ego_index >= 0 && scenario.tracks[scenario.ego_index].valid_at(step)
                      ? scenario.ego_index
                      : -1;
  const std::vector<std::string> roles(n, "log_replay");
  return describe_scene(scenario, state, roles, ego);
}

std::vector<TrafficLightDrawing> traffic_lights_at(const Scenario& scenario, int step) {
  std::vector<TrafficLightDrawing> lights;
  lights.reserve(scenario.traffic_lights.size());
  for (const TrafficLight& l : scenario.traffic_lights) {
    const bool observed = step >= 0 && static_cast<std::size_t>(step) < l.state.size();
    lights.push_back({l.lane_id, l.stop_point_m, observed ? l.state[step] : SignalState::kUnknown});
  }
  return lights;
}

TrajectoryOverlay log_future_overlay(const Scenario& scenario, int track_index, int from_step,
                                     int num_steps) {
  IMAPSIM_CHECK(track_index >= 0 && track_index < static_cast<int>(scenario.tracks.size()),
                "track index ", track_index);
  const Track& t = scenario.tracks[track_index];
  TrajectoryOverlay o;
  o.kind = OverlayKind::kGroundTruth;
  o.track_id = t.id;
  for (int s = std::max(from_step, 0); s < scenario.num_steps && static_cast<int>(o.points_m.size()) < num_steps; ++s)
    if (t.valid_at(s)) o.points_m.push_back(t.position_m[s]);
  return o;
}

}  // namespace imapsim
