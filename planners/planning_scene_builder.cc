#include "planners/planning_scene_builder.h"

#include "agents/imap/imap_model.h"
#include "learning/torch_unicycle.h"
#include "env/core/error.h"

namespace imapsim::planners {

PlanningSceneBuilder::PlanningSceneBuilder(const Scenario& scenario, const SceneBuildOptions& o)
    : scenario_(&scenario), options_(o) {
  IMAPSIM_CHECK(o.history_steps >= 0 && o.future_steps >= 1 && o.max_agents >= 1 && o.max_polylines >= 1 &&
                    o.points_per_segment >= 2 && o.agent_radius_m >= 0.0 && o.map_radius_m >= 0.0,
                "planning scene options out of range");
  segments_ = learning::split_map(scenario.road_graph, o.points_per_segment);
}


learning::PredictionScene PlanningSceneBuilder::build(const WorldView& world, int ego) {
  const Scenario& sc = *scenario_;
  const EnvState& now = world.now();
  const int n = static_cast<int>(sc.tracks.size());
  IMAPSIM_CHECK(ego >= 0 && ego < n && now.present[ego], "planning scene: the ego (index ", ego,
                ") is not present at step ", now.step);
  const int t = now.step;
  const auto& o = options_;

  std::vector<Vec2> positions(n);
  for (int i = 0; i < n; ++i) positions[i] = now.agents[i].position();
  rows_.assign(1, ego);
  for (int i : learning::nearest_others(positions, now.present, ego, o.agent_radius_m)) {
    if (static_cast<int>(rows_.size()) >= o.max_agents) break;
    rows_.push_back(i);
  }
  frame_ = Se2::to_frame_of(now.agents[ego].position(), now.agents[ego].heading_rad());

  const long a = static_cast<long>(rows_.size());
  const long steps = o.history_steps + 1 + o.future_steps;
  learning::PredictionScene ps;
  ps.current = o.history_steps;
  ps.history_steps = o.history_steps;
  ps.ego_index = 0;
  auto& s = ps.scene;
  s.states = torch::zeros({1, a, steps, learning::kStateDim});
  s.valid = torch::zeros({1, a, steps});
  s.attr = torch::zeros({1, a, learning::kAgentAttrDim});
  float* st = s.states.data_ptr<float>();
  float* va = s.valid.data_ptr<float>();
  for (long k = 0; k < a; ++k) {
    const int i = rows_[k];
    learning::put_attributes(sc.tracks[i], s.attr.data_ptr<float>() + k * learning::kAgentAttrDim);
    for (long u = 0; u < steps; ++u) {
      const int step = t - o.history_steps + static_cast<int>(u);
      va[k * steps + u] = learning::put_world_state(world, i, step, frame_, st + (k * steps + u) * learning::kStateDim) ? 1.0f : 0.0f;
    }
  }
  s.map_points = torch::zeros({1, o.max_polylines, o.points_per_segment, learning::kMapPointDim});
  s.map_mask = torch::zeros({1, o.max_polylines, o.points_per_segment});
  std::vector<std::vector<Vec2>> anchors;
  for (int i : rows_)
    anchors.push_back(learning::path_anchors(positions[i], now.agents[i].heading_rad(), now.agents[i].speed_mps));
  const auto chosen = learning::select_segments(o.map_selection, segments_, anchors, o.map_radius_m, o.max_polylines);
  learning::put_map(sc, segments_, chosen, frame_, t, o.points_per_segment, s.map_points.data_ptr<float>(),
                s.map_mask.data_ptr<float>());
  return ps;
}

}  // namespace imapsim::planners
