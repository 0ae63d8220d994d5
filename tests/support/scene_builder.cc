#include "tests/support/scene_builder.h"

namespace imapsim::testing {

RoadGraph straight_road(const StraightRoad& road) {
  std::vector<Polyline> lines;
  auto line = [&](std::int64_t id, RoadType type, double y) {
    Polyline p;
    p.id = id;
    p.type = type;
    for (double x = road.x0_m; x <= road.x0_m + road.length_m + 1e-9; x += road.point_spacing_m)
      p.points_m.push_back({x, y});
    lines.push_back(std::move(p));
  };
  for (int l = 0; l < road.lanes; ++l) line(100 + l, RoadType::kLane, l * road.lane_width_m);
  line(200, RoadType::kRoadEdge, -0.5 * road.lane_width_m);
  line(201, RoadType::kRoadEdge, (road.lanes - 0.5) * road.lane_width_m);
  return RoadGraph(std::move(lines));
}

Track straight_track(std::int64_t id, double x, double y, double speed, int steps, AgentType type) {
  Track t;
  t.id = id;
  t.type = type;
  t.length_m = type == AgentType::kVehicle ? 4.8 : 0.8;
  t.width_m = type == AgentType::kVehicle ? 2.0 : 0.8;
  for (int k = 0; k < steps; ++k) {
    t.position_m.push_back({x + speed * 0.1 * (k - 10), y});
    t.velocity_mps.push_back({speed, 0.0});
    t.heading_rad.push_back(0.0);
    t.valid.push_back(1);
  }
  return t;
}

Scenario scenario_with(std::vector<Track> tracks, const StraightRoad& road) {
  Scenario s;
  s.name = "synthetic";
  s.source = "synthetic scene";
  s.num_steps = tracks.empty() ? 91 : static_cast<int>(tracks.front().valid.size());
  s.tracks = std::move(tracks);
  s.road_graph = straight_road(road);
  s.metadata.sdc_track_index = 0;
  choose_ego(s);
  return s;
}

Scenario busy_road_scenario(int others) {
  std::vector<Track> tracks;
  tracks.push_back(straight_track(1, 0.0, 0.0, 10.0));
  for (int i = 0; i < others; ++i) {
    const double x = (i % 2 == 0 ? 1 : -1) * (12.0 + 9.0 * (i / 2));
    tracks.push_back(straight_track(10 + i, x, (i % 3 == 0) ? 3.7 : 0.0, 8.0 + 0.5 * i));
  }
  return scenario_with(std::move(tracks));
}

}  // namespace imapsim::testing
