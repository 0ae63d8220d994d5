// The planners on real WOMD scenes (../shared/data/womd/val), built into windows by
// WindowDataset as the controller will: real agent counts with padding, 96 map segments, the
// ego's nearest lane as reference and the road edges near it. The network is untrained (fixed
// seed), so this checks the plumbing on real geometry, not plan quality under IMAP.
#include <gtest/gtest.h>

#include "env/io/scenario_dir.h"
#include "planners/ego_rollout.h"
#include "planners/ilf_mpc.h"
#include "planners/ibr_mpc.h"
#include "agents/imap/imap_predictor.h"
#include "learning/baseline_predictors.h"
#include "planners/road_tensors.h"
#include "learning/segment_distances.h"
#include "planners/tensor_geometry.h"
#include "tests/planners/planning_fixture.h"
#include "tests/support/test_data.h"

namespace imapsim::planners {
namespace {

struct RealProblem {
  PlanningProblem problem;
  std::string name;
  // Logged ego positions (planning frame) with their capped world-frame road-edge distance.
  std::vector<std::pair<Vec2, double>> checks;
};

// The first scenes of val/ (name order) that have 5 s of future after step 10.
std::vector<RealProblem> real_problems(int count) {
  const auto scenes = load_scenario_dir(imapsim::testing::shared_data_dir() / "womd" / "val", count + 2);
  std::vector<RealProblem> out;
  for (const auto& s : scenes) {
    if (static_cast<int>(out.size()) == count) break;
    if (s.num_steps < 61 || !s.ego().valid_over(0, 60)) continue;
    RealProblem r;
    r.name = s.name;
    r.problem.scene = testing::planning_scene(s, 50, 8);
    const auto& ego = s.ego();
    const Se2 frame = Se2::to_frame_of(ego.position_m[10], ego.heading_rad[10]);
    r.problem.reward.reference = nearest_lane_tensor(s.road_graph, ego.position_m[10], frame);
    r.problem.reward.target_heading_rad = 0.0;
    r.problem.reward.road_edge_field = road_edge_field(s.road_graph, ego.position_m[10], frame);
    const double cap = r.problem.reward.road_edge_field.config().cap_m;
    for (int t = 10; t <= 40; t += 5) {  // within the field (80 m) over the 3 s horizon
      const auto hit = s.road_graph.nearest(ego.position_m[t], RoadType::kRoadEdge);
      r.checks.push_back({frame.apply(ego.position_m[t]), hit ? std::min(hit->distance_m, cap) : cap});
    }
    out.push_back(std::move(r));
  }
  return out;
}

MpcConfig real_mpc() {
  MpcConfig c;
  c.horizon = 30;
  c.cem.samples = 32;
  c.cem.elites = 4;
  c.weights.accel = 0.01;
  c.weights.yaw_rate = 0.1;
  c.seed = 3;
  return c;
}

TEST(WomdPlanning, PlansAreFiniteInsideTheBoundsAndBeatStandingStill) {
  torch::set_num_threads(1);
  const auto problems = real_problems(2);
  ASSERT_EQ(problems.size(), 2u) << "expected two val/ scenes with 5 s of ego future";
  for (const auto& [problem, name, checks] : problems) {
    SCOPED_TRACE(name);
    // The ego's reference lane lies near it (the lane it drives on, in the ego frame).
    EXPECT_LT(learning::point_polyline_distance(torch::zeros({1, 2}), problem.reward.reference).item<float>(), 5.0f);

    IlfConfig c;
    c.mpc = real_mpc();
    c.iterations = 8;
    auto log = std::make_shared<learning::LogReplayPredictor>();
    const auto r = IlfMpc(c, log).plan(problem);

    ASSERT_TRUE(torch::isfinite(r.ego_states).all().item<bool>());
    // The edge field is in the planning frame: at the logged ego positions it gives the
    // world-frame distance to the nearest road edge (RoadGraph), capped, to the interpolation bound.
    for (const auto& [pos, expected] : checks) {
      const auto d = problem.reward.road_edge_field.distance(torch::tensor({{pos.x, pos.y}}))[0].item<double>();
      EXPECT_NEAR(d, expected, 0.15) << "at (" << pos.x << ", " << pos.y << ")";
    }
    EXPECT_LE(r.actions.select(-1, 0).abs().max().item<float>(), 5.0f);
    EXPECT_LE(r.actions.select(-1, 1).abs().max().item<float>(), 1.0f);
    // Against the recorded others, the plan scores better than braking to a stop.
    log->prepare(problem.scene, 30);
    auto stop = torch::zeros({30, 2});
    stop.select(1, 0).fill_(-5.0);
    const auto states = rollout_ego(problem.scene.ego_state0(), stop.unsqueeze(0), c.mpc.cem.dynamics);
    const double stop_reward =
        detail::score(c.mpc, problem, states, stop.unsqueeze(0), log->predict(states)).total.item<double>();
    EXPECT_GT(r.total_reward(), stop_reward);

    // ILF and IBR with the policy in the loop run on the real window (padding, 96 segments).
    IlfConfig ci = c;
    ci.iterations = 2;
    auto imap_pred = std::make_shared<imap::ImapPredictor>(testing::random_net());
    const auto ri = IlfMpc(ci, imap_pred).plan(problem);
    ASSERT_TRUE(torch::isfinite(ri.prediction.states).all().item<bool>());
    EXPECT_TRUE(torch::isfinite(ri.reward.total).all().item<bool>());
    // 2 iterations of 32 rows, plus 2 rows each for the start (the warm start against the
    // reference guess) and for the result (the final mean against the best sample).
    EXPECT_EQ(ri.predictor_rows, 2 + 2 * 32 + 2);
    EXPECT_EQ(ri.record.iterations.size(), 2u);
    IbrConfig cb;
    cb.mpc = c.mpc;
    cb.outer_iterations = 3;
    const auto rb = IbrMpc(cb, imap_pred).plan(problem);
    EXPECT_TRUE(torch::isfinite(rb.reward.total).all().item<bool>());
    EXPECT_EQ(rb.predictor_rows, 2 + 2 + 2);  // the first outer iteration reuses the start's row
  }
}

}  // namespace
}  // namespace imapsim::planners
