#include "learning/dataset.h"

#include <gtest/gtest.h>

#include <cmath>

#include "learning/torch_unicycle.h"
#include "tests/support/tiny_scenes.h"

namespace imapsim::learning {
namespace {

using testing::TinyAgent;
using testing::tiny_scene;

WindowConfig small_window() { return testing::tiny_window(8); }

TEST(WindowDataset, ListsStartStepsAndSkipsScenesWithoutFuture) {
  std::vector<Scenario> scenes = {tiny_scene({{0, 0, 0, 5}}), tiny_scene({{0, 0, 0, 5}}, 11)};
  WindowDataset d(scenes, small_window(), 10, 60);
  EXPECT_EQ(d.num_scenes(), 1u);  // the 11-step scene has no future
  EXPECT_EQ(d.size(), 51u);       // t0 = 10 .. 60
  EXPECT_EQ(d.window(0).t0, 10);
  EXPECT_EQ(d.window(50).t0, 60);
  WindowDataset strided(scenes, small_window(), 10, 60, 10);
  EXPECT_EQ(strided.size(), 6u);
}

TEST(WindowDataset, EgoCentredAgentsNearestFirstWithMasks) {
  // Ego at the origin heading 0.5 rad; far agent (beyond 50 m) excluded; one agent appears late.
  auto s = tiny_scene({{100, 50, 0.5, 6.0},
                       {100 + 30, 50, 0.0, 3.0},
                       {100 + 10, 50, 0.0, 3.0, 0.0, 0.0, AgentType::kPedestrian},
                       {100 + 200, 50, 0.0, 3.0},
                       {100 - 20, 50, 0.0, 3.0, 0.0, 0.0, AgentType::kCyclist, 8, 90}});
  WindowDataset d({s}, small_window(), 10, 10);
  ASSERT_EQ(d.size(), 1u);
  const std::size_t idx = 0;
  auto b = d.batch({&idx, 1});
  const int t0 = 10;  // index of t0 in the T axis (history_steps)
  auto st = b.states[0];
  EXPECT_NEAR(st[0][t0][kX].item<float>(), 0.0f, 1e-4);
  EXPECT_NEAR(st[0][t0][kY].item<float>(), 0.0f, 1e-4);
  EXPECT_NEAR(st[0][t0][kCos].item<float>(), 1.0f, 1e-6);
  EXPECT_NEAR(st[0][t0][kSpeed].item<float>(), 6.0f, 1e-5);
  // Order: ego, then nearest: pedestrian (~10 m), cyclist (~20 m), vehicle (~30 m); 200 m out.
  EXPECT_EQ(b.attr[0][1][2 + 1].item<float>(), 1.0f);  // pedestrian one-hot
  EXPECT_EQ(b.attr[0][2][2 + 2].item<float>(), 1.0f);  // cyclist
  EXPECT_EQ(b.attr[0][3][2 + 0].item<float>(), 1.0f);  // vehicle
  EXPECT_NEAR(b.attr[0][0][0].item<float>(), 4.5f, 1e-6);
  // The cyclist appears at step 8: history steps 0..7 of the window (t = 0..7) are invalid.
  auto v = b.valid[0][2];
  for (int k = 0; k < 8 - (t0 - 10); ++k) EXPECT_EQ(v[k].item<float>(), 0.0f) << k;
  EXPECT_EQ(v[8].item<float>(), 1.0f);
  EXPECT_EQ(b.states[0][2][0].abs().sum().item<float>(), 0.0f);  // invalid samples are zero
  // Relative geometry is preserved by the re-centring.
  auto d_ego_veh = (st[3][t0].narrow(0, 0, 2) - st[0][t0].narrow(0, 0, 2)).norm().item<float>();
  const auto& tr = s.tracks[1];
  EXPECT_NEAR(d_ego_veh, (tr.position_m[10] - s.tracks[0].position_m[10]).norm(), 1e-3);
  // window_agents names the tracks behind the tensor rows: ego, pedestrian, cyclist, vehicle.
  EXPECT_EQ(d.window_agents(0), (std::vector<int>{0, 2, 4, 1}));
}

TEST(WindowDataset, MapSegmentsOfPPointsWithDirectionsTypesAndLights) {
  auto s = tiny_scene({{0, 0, 0, 5}});
  WindowDataset d({s}, small_window(), 10, 10);
  const std::size_t idx = 0;
  auto b = d.batch({&idx, 1});
  ASSERT_EQ(b.map_points.sizes(), (std::vector<long>{1, 8, 5, kMapPointDim}));
  EXPECT_EQ(b.map_mask.sum().item<float>(), 8 * 5);  // plenty of nearby segments: all full
  auto pts = b.map_points[0];
  for (long l = 0; l < 8; ++l)
    for (long k = 0; k < 5; ++k) {
      const float ux = pts[l][k][2].item<float>(), uy = pts[l][k][3].item<float>();
      EXPECT_NEAR(ux * ux + uy * uy, 1.0f, 1e-5);
      EXPECT_EQ(pts[l][k].narrow(0, 4 + kNumLightClasses, kNumRoadTypes).sum().item<float>(), 1.0f);
      const bool lane = pts[l][k][4 + kNumLightClasses + static_cast<int>(RoadType::kLane)].item<float>() > 0.5;
      const bool lit = pts[l][k].narrow(0, 4, kNumLightClasses).sum().item<float>() > 0.5;
      // The light controls lane 100 (y = -3.5 in the scene): only its points carry "go".
      if (lit) {
        EXPECT_TRUE(lane);
        EXPECT_EQ(pts[l][k][4 + light_class(SignalState::kGo)].item<float>(), 1.0f);
        EXPECT_NEAR(pts[l][k][1].item<float>(), -3.5f, 1e-3);
      }
    }
  // Nearest segments come first.
  auto dist = [&](long l) { return pts[l].narrow(-1, 0, 2).norm(2, -1).min().item<float>(); };
  for (long l = 1; l < 8; ++l) EXPECT_LE(dist(l - 1), dist(l) + 1e-4);
  EXPECT_EQ(light_class(SignalState::kStop), 0);
  EXPECT_EQ(light_class(SignalState::kFlashingCaution), 1);
  EXPECT_EQ(light_class(SignalState::kUnknown), 3);
}

TEST(WindowDataset, AugmentationIsSeededAndKeepsGeometry) {
  auto s = tiny_scene({{0, 0, 0, 5}, {10, 3, 0.2, 4}, {-8, -3, 0.1, 6}});
  WindowDataset d({s}, small_window(), 10, 60);
  std::vector<std::size_t> idx(d.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  AugmentConfig aug{0.5, 0.5, 10.0, 0.8, 0.0};
  std::mt19937_64 r1(5), r2(5);
  auto a = d.batch(idx, &r1, aug), b = d.batch(idx, &r2, aug);
  EXPECT_TRUE(torch::equal(a.states, b.states));
  EXPECT_TRUE(torch::equal(a.map_points, b.map_points));
  auto plain = d.batch(idx);
  EXPECT_FALSE(torch::equal(a.states, plain.states));
  // Rigid transforms keep speeds and pairwise distances when the centre agent is unchanged.
  int kept = 0;
  for (std::size_t i = 0; i < idx.size(); ++i) {
    // Same centre and order (the three agents have distinct speeds): only the frame changed.
    if (!torch::equal(a.states[i].select(-1, kSpeed), plain.states[i].select(-1, kSpeed))) continue;
    auto da = (a.states[i][0][10].narrow(0, 0, 2) - a.states[i][1][10].narrow(0, 0, 2)).norm();
    auto dp = (plain.states[i][0][10].narrow(0, 0, 2) - plain.states[i][1][10].narrow(0, 0, 2)).norm();
    EXPECT_NEAR(da.item<float>(), dp.item<float>(), 1e-3);
    ++kept;
  }
  EXPECT_GT(kept, 0);
  EXPECT_TRUE(torch::allclose(a.states.select(-1, kSpeed).sum(), plain.states.select(-1, kSpeed).sum()));
}

TEST(WindowDataset, NllsPerturbationGivesFeasibleRejoiningTargets) {
  auto s = tiny_scene({{0, 0, 0, 8, 0.05}});
  WindowConfig w = small_window();
  WindowDataset d({s}, w, 20, 20);
  const std::size_t idx = 0;
  AugmentConfig aug{0.0, 0.0, 10.0, 0.8, 1.0};
  std::mt19937_64 rng(3);
  auto p = d.batch({&idx, 1}, &rng, aug);
  auto plain = d.batch({&idx, 1});
  auto sp = p.states[0][0], s0 = plain.states[0][0];
  EXPECT_TRUE(torch::equal(sp.narrow(0, 0, 10), s0.narrow(0, 0, 10)));  // history untouched
  EXPECT_GT((sp[10] - s0[10]).abs().max().item<float>(), 1e-3);         // start perturbed
  // Rejoins the log by the end of the horizon.
  EXPECT_LT((sp[40].narrow(0, 0, 2) - s0[40].narrow(0, 0, 2)).norm().item<float>(), 0.5f);
  // Feasible: each step is a unicycle step with in-bounds actions (speed change <= 0.5 m/s).
  auto dv = (sp.narrow(0, 11, 30).select(-1, kSpeed) - sp.narrow(0, 10, 30).select(-1, kSpeed)).abs();
  EXPECT_LE(dv.max().item<float>(), 0.5f + 1e-4);
}

}  // namespace
}  // namespace imapsim::learning
