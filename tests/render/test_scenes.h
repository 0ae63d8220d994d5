#pragma once
// Small hand-built scenes shared by the renderer tests.
#include <cmath>

#include "env/draw/scene_drawing.h"

namespace imapsim::testing {

inline OrientedBox make_box(Vec2 c, double heading_rad, double length_m, double width_m) {
  return {c, std::cos(heading_rad), std::sin(heading_rad), length_m, width_m};
}

// One agent of `role` at `center`, the camera hint at the origin, no roads.
inline SceneDrawing one_agent_scene(Vec2 center, double heading_rad, const std::string& role = "idm") {
  SceneDrawing s;
  AgentDrawing a;
  a.box = make_box(center, heading_rad, 10.0, 4.0);
  a.track_id = 7;
  a.role = role;
  s.agents.push_back(a);
  s.ego_position_m = Vec2{0.0, 0.0};
  return s;
}

// A busy scene: a grid of roads of every type, a dozen agents, every overlay kind.
inline SceneDrawing busy_scene() {
  SceneDrawing s;
  for (int k = -5; k <= 5; ++k) {
    RoadDrawing lane{RoadType::kLane, {}}, edge{RoadType::kRoadEdge, {}}, line{RoadType::kRoadLine, {}};
    for (int i = -60; i <= 60; ++i) {
      lane.points_m.push_back({i * 1.0, k * 7.0 + 0.02 * i * std::sin(0.1 * i)});
      edge.points_m.push_back({k * 9.0 + 1.5, i * 1.0});
      line.points_m.push_back({i * 1.0, k * 7.0 + 3.5});
    }
    s.roads.push_back(lane);
    s.roads.push_back(edge);
    s.roads.push_back(line);
  }
  s.roads.push_back({RoadType::kCrosswalk, {{-3, -3}, {3, -3}, {3, 3}, {-3, 3}}});
  s.roads.push_back({RoadType::kStopSign, {{5, 5}}});
  s.roads.push_back({RoadType::kSpeedBump, {{-10, 0}, {-9, 0}, {-9, 4}, {-10, 4}}});
  const char* roles[] = {"imap", "log_replay", "constant_velocity", "idm", "sampp", "other"};
  for (int i = 0; i < 12; ++i) {
    AgentDrawing a;
    a.box = make_box({-25.0 + 5.0 * i, 0.5 * i}, 0.3 * i, 4.5, 1.9);
    a.track_id = 100 + i;
    a.role = roles[i % 6];
    a.collided = i == 3;
    a.offroad = i == 4;
    a.is_ego = i == 6;
    s.agents.push_back(a);
  }
  for (OverlayKind k : {OverlayKind::kEgoPlan, OverlayKind::kPrediction, OverlayKind::kCemSample,
                        OverlayKind::kGroundTruth}) {
    TrajectoryOverlay t;
    t.kind = k;
    t.track_id = 106;
    for (int i = 0; i < 30; ++i) t.points_m.push_back({5.0 + i, 3.0 + 0.05 * i * i + static_cast<int>(k)});
    s.overlays.push_back(t);
  }
  s.time_s = 3.7;
  s.ego_position_m = Vec2{5.0, 3.0};
  s.ego_heading_rad = 1.8;
  return s;
}

}  // namespace imapsim::testing
