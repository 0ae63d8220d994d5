#include "planners/edge_field.h"

#include <gtest/gtest.h>

#include <cmath>

#include "env/core/error.h"
#include "planners/reward.h"
#include "planners/road_tensors.h"
#include "learning/segment_distances.h"
#include "planners/tensor_geometry.h"

namespace imapsim::planners {
namespace {

// A bent edge (0.5 m sampling, as in WOMD) plus a short diagonal one.
torch::Tensor edges() {
  std::vector<double> flat;
  for (int i = 0; i < 80; ++i) {
    const double x0 = -20.0 + 0.5 * i, x1 = x0 + 0.5;
    auto y = [](double x) { return 4.0 + 0.02 * x * x; };
    flat.insert(flat.end(), {x0, y(x0), x1, y(x1)});
  }
  flat.insert(flat.end(), {5.0, -6.0, 9.0, -2.0});
  return torch::tensor(flat, torch::kFloat64).reshape({-1, 4});
}

TEST(EdgeField, MatchesExactDistancesWithinTheInterpolationBound) {
  EdgeFieldConfig c;
  c.half_extent_m = 30.0, c.cell_m = 0.2, c.cap_m = 3.0;
  const EdgeField field(edges(), 1.0, -1.0, c);
  torch::manual_seed(3);
  const auto pts = torch::rand({4000, 2}, torch::kFloat64) * 40.0 - 20.0;  // inside the grid
  const auto exact = learning::point_segments_min_distance(pts, edges()).clamp_max(c.cap_m);
  const auto approx = field.distance(pts);
  ASSERT_EQ(approx.sizes(), exact.sizes());
  // Bilinear interpolation of exact cell-centre values: never more than cell / sqrt(2) off
  // (the field may only over-estimate near the edge's V-shaped minimum), and close on average.
  const auto err = approx - exact;
  EXPECT_LE(err.abs().max().item<double>(), c.cell_m / std::sqrt(2.0) + 1e-4);
  EXPECT_LT(err.abs().mean().item<double>(), 0.02);
  // Far from every edge, or outside the grid: the cap.
  EXPECT_NEAR(field.distance(torch::tensor({{0.0, -15.0}, {200.0, 4.0}}, torch::kFloat64))[0].item<double>(), 3.0,
              1e-6);
  EXPECT_NEAR(field.distance(torch::tensor({{200.0, 4.0}}, torch::kFloat64))[0].item<double>(), 3.0, 1e-6);
  // On a cell centre the value is exact (to float rounding).
  const auto centre = torch::tensor({{1.0 - 30.0 + 0.2 * 150, -1.0 - 30.0 + 0.2 * 165}}, torch::kFloat64);
  EXPECT_NEAR(field.distance(centre)[0].item<double>(),
              learning::point_segments_min_distance(centre, edges()).clamp_max(3.0)[0].item<double>(), 1e-5);
}

TEST(EdgeField, OffroadTermAgreesWithExactSegments) {
  // Ego candidates driving across the bent edge at several offsets.
  const long m = 6, h = 20;
  auto states = torch::zeros({m, h, 5}, torch::kFloat64);
  for (long i = 0; i < m; ++i)
    for (long k = 0; k < h; ++k)
      states[i][k] = torch::tensor({-5.0 + 0.5 * k, 1.0 + 0.6 * i, 1.0, 0.0, 5.0}, torch::kFloat64);
  JointTrajectories j;
  j.ego_states = states;
  j.ego_actions = torch::zeros({m, h, 2}, torch::kFloat64);
  j.ego_size = torch::tensor({4.5, 2.0}, torch::kFloat64);
  j.agent_states = torch::zeros({1, 1, h, 5}, torch::kFloat64);
  j.agent_mask = torch::zeros({1, 1, h}, torch::kFloat64);
  j.agent_sizes = torch::tensor({{4.5, 2.0}}, torch::kFloat64);
  RewardWeights w;
  w.proximity = w.heading = w.accel = w.yaw_rate = w.lane = w.collision = 0.0;
  w.offroad = 1.0;
  RewardContext exact;
  exact.road_edges = edges();
  RewardContext by_field;
  by_field.road_edge_field = EdgeField(edges(), 0.0, 0.0, {});
  const auto a = evaluate_reward(w, exact, j).offroad, b = evaluate_reward(w, by_field, j).offroad;
  EXPECT_LT(a.min().item<double>(), -1.0);  // some candidates do cross
  // Per step the depth differs by at most the interpolation bound.
  EXPECT_LE((a - b).abs().max().item<double>(), h * 0.2 / std::sqrt(2.0));
  EXPECT_LE(b.max().item<double>(), 0.0);
  // A cap below the cover radius would silently drop the penalty: refused.
  EdgeFieldConfig tiny;
  tiny.cap_m = 0.5;
  by_field.road_edge_field = EdgeField(edges(), 0.0, 0.0, tiny);
  EXPECT_THROW(evaluate_reward(w, by_field, j), ContractError);
}

TEST(EdgeField, FromARoadGraphInThePlanningFrame) {
  std::vector<Polyline> p(1);
  p[0] = {1, RoadType::kRoadEdge, {{100, 5}, {110, 5}, {300, 5}}};
  const RoadGraph g(std::move(p));
  const Se2 frame = Se2::to_frame_of({100, 0}, 0.0);
  const auto f = road_edge_field(g, {100, 0}, frame);
  // The edge is 5 m to the left of the ego (capped at 3 m) and 1 m from (0, 4).
  EXPECT_NEAR(f.distance(torch::tensor({{0.0, 0.0}}))[0].item<float>(), 3.0f, 1e-5);
  EXPECT_NEAR(f.distance(torch::tensor({{0.0, 4.0}}))[0].item<float>(), 1.0f, 1e-4);
  EXPECT_NEAR(f.distance(torch::tensor({{50.0, 5.1}}))[0].item<float>(), 0.1f, 0.15);
  EXPECT_THROW(EdgeField(torch::zeros({2, 3}), 0.0, 0.0), ContractError);
}

}  // namespace
}  // namespace imapsim::planners
