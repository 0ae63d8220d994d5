#pragma once
// Tiny in-memory scenes for the learning and IMAP tests (no loader needed): agents driving along straight
// or gently curving paths with consistent logged velocities, and a few lane polylines.
#include <cmath>
#include <vector>

#include "env/scenario.h"
#include "learning/dataset.h"

namespace imapsim::testing {

// Agent i starts at (x0, y0) with heading h0 and speed v, turning at yaw rate r, accelerating a.
struct TinyAgent {
  double x0, y0, h0, v, r = 0.0, a = 0.0;
  AgentType type = AgentType::kVehicle;
  int first_valid = 0, last_valid = 90;
};

inline Scenario tiny_scene(const std::vector<TinyAgent>& agents, int num_steps = 91, double offset_x = 0.0) {
  Scenario s;
  s.name = "tiny";
  s.num_steps = num_steps;
  s.current_step = 10;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const TinyAgent& a = agents[i];
    Track t;
    t.id = static_cast<std::int64_t>(i);
    t.type = a.type;
    t.length_m = a.type == AgentType::kVehicle ? 4.5 : 0.8;
    t.width_m = a.type == AgentType::kVehicle ? 2.0 : 0.8;
    double x = a.x0 + offset_x, y = a.y0, h = a.h0, v = a.v;
    for (int k = 0; k < num_steps; ++k) {
      const bool valid = k >= a.first_valid && k <= a.last_valid;
      t.valid.push_back(valid ? 1 : 0);
      t.position_m.push_back(valid ? Vec2{x, y} : Vec2{-10000, -10000});
      t.velocity_mps.push_back(valid ? Vec2{v * std::cos(h), v * std::sin(h)} : Vec2{-10000, -10000});
      t.heading_rad.push_back(valid ? h : -10000);
      x += 0.1 * v * std::cos(h), y += 0.1 * v * std::sin(h);
      h += 0.1 * a.r;
      v = std::max(0.0, v + 0.1 * a.a);
    }
    s.tracks.push_back(std::move(t));
  }
  std::vector<Polyline> lines;
  for (int lane = 0; lane < 3; ++lane) {
    Polyline p;
    p.id = 100 + lane;
    p.type = lane == 2 ? RoadType::kRoadEdge : RoadType::kLane;
    for (int k = 0; k <= 60; ++k) p.points_m.push_back({offset_x - 20.0 + 2.0 * k, -3.5 + 3.5 * lane});
    lines.push_back(std::move(p));
  }
  s.road_graph = RoadGraph(std::move(lines));
  TrafficLight tl;
  tl.lane_id = 100;
  tl.stop_point_m = {offset_x + 30.0, -3.5};
  tl.state.assign(num_steps, SignalState::kGo);
  s.traffic_lights.push_back(tl);
  s.ego_index = 0;
  return s;
}

// A few different scenes for training tests.
inline std::vector<Scenario> tiny_scenes(int n) {
  std::vector<Scenario> out;
  for (int i = 0; i < n; ++i) {
    const double v = 5.0 + i;
    out.push_back(tiny_scene({{0, 0, 0, v, 0.05 * (i % 3 - 1), 0.3},
                              {-12, 3.5, 0.02, v + 1.0, 0.0, -0.5},
                              {15, -3.5, 0.0, v - 2.0, 0.1, 0.0},
                              {5, 8, -1.5, 1.2, 0.0, 0.0, AgentType::kPedestrian}},
                             91, 1000.0 * i));
  }
  return out;
}

// The small training window these tests share: 4 agents, 5 points per map segment.
inline learning::WindowConfig tiny_window(int max_polylines, int horizon = learning::WindowConfig{}.horizon) {
  learning::WindowConfig w;
  w.max_agents = 4;
  w.max_polylines = max_polylines;
  w.points_per_segment = 5;
  w.horizon = horizon;
  return w;
}

}  // namespace imapsim::testing
