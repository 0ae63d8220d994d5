// `imapsim eval closed-loop` (apps/eval/closed_loop_eval.h) on synthetic roads, where the
// answers are known: constant velocity reproduces straight constant-speed logs exactly, two
// vehicles driven into each other collide, and IDM behind a slower leader does not.
#include "apps/eval/closed_loop_eval.h"

#include <gtest/gtest.h>

#include "agents/registry.h"
#include "env/core/error.h"
#include "tests/support/scene_builder.h"

namespace imapsim::apps::eval {
namespace {

using imapsim::testing::scenario_with;
using imapsim::testing::straight_track;

ClosedLoopConfig config(std::vector<std::string> controllers) {
  ClosedLoopConfig c;
  c.controllers = std::move(controllers);
  c.steps = 60;
  return c;
}

TEST(ClosedLoopEval, ConstantVelocityReproducesStraightLogsExactly) {
  std::vector<Scenario> scenes{
      scenario_with({straight_track(0, 0, 0, 10), straight_track(1, 30, 0, 10), straight_track(2, 5, 3.7, 12)})};
  const auto r = run_closed_loop(scenes, config({"constant_velocity"}));
  ASSERT_EQ(r.rows.size(), 1u);
  const auto& row = r.rows[0];
  EXPECT_EQ(row.scenes, 1);
  EXPECT_EQ(row.vehicles, 3);  // the ego and both others within 50 m
  EXPECT_EQ(row.scored, 3);
  EXPECT_NEAR(row.ade_m, 0.0, 1e-6);
  EXPECT_NEAR(row.fde_m, 0.0, 1e-6);
  EXPECT_EQ(row.collided, 0);
  EXPECT_EQ(row.offroad, 0);
  EXPECT_EQ(r.episodes.size(), 1u);
}

TEST(ClosedLoopEval, CountsCollisionsAndIdmAvoidsThem) {
  // A leader at 2 m/s 20 m ahead of a follower at 12 m/s: constant velocity runs into it within
  // 2 s (both are driven), IDM brakes behind it.
  std::vector<Scenario> scenes{scenario_with({straight_track(0, 0, 0, 12), straight_track(1, 20, 0, 2)})};
  const auto r = run_closed_loop(scenes, config({"constant_velocity", "idm"}));
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0].controller, "constant_velocity");
  EXPECT_EQ(r.rows[0].collided, 2);
  EXPECT_EQ(r.rows[0].collided_with_replayed, 0);  // with each other
  EXPECT_DOUBLE_EQ(r.rows[0].collision_rate(), 1.0);
  EXPECT_EQ(r.rows[1].controller, "idm");
  EXPECT_EQ(r.rows[1].collided, 0);
  EXPECT_GT(r.rows[1].ade_m, 0.0);  // it did not follow the (colliding) log
  const std::string table = format_closed_loop(r, config({"constant_velocity", "idm"}));
  EXPECT_NE(table.find("idm"), std::string::npos);
  const auto j = closed_loop_json(r, config({"constant_velocity", "idm"}));
  EXPECT_EQ(j.at("rows").size(), 2u);
  EXPECT_EQ(j.at("rows")[0].at("collision_rate").get<double>(), 1.0);
}

TEST(ClosedLoopEval, SplitsOutCollisionsWithReplayedAgents) {
  // A car 60 m behind the ego (beyond the 50 m radius: it replays its log) at 20 m/s runs into
  // the ego at 10 m/s after about 5.5 s; constant velocity cannot avoid it, IDM cannot either.
  std::vector<Scenario> scenes{scenario_with({straight_track(0, 0, 0, 10), straight_track(1, -60, 0, 20)})};
  const auto r = run_closed_loop(scenes, config({"constant_velocity"}));
  EXPECT_EQ(r.rows[0].vehicles, 1);
  EXPECT_EQ(r.rows[0].collided, 1);
  EXPECT_EQ(r.rows[0].collided_with_replayed, 1);
  EXPECT_DOUBLE_EQ(r.rows[0].replayed_collision_rate(), 1.0);
  EXPECT_EQ(closed_loop_json(r, config({"constant_velocity"})).at("rows")[0].at("replayed_collision_rate").get<double>(), 1.0);
}

TEST(ClosedLoopEval, SkipsShortScenesAndNeedsAModelForImap) {
  std::vector<Scenario> scenes{scenario_with({straight_track(0, 0, 0, 10, 91)}),
                               scenario_with({straight_track(0, 0, 0, 10, 40)})};
  const auto r = run_closed_loop(scenes, config({"constant_velocity"}));
  EXPECT_EQ(r.scenes_read, 2);
  EXPECT_EQ(r.scenes_used, 1);
  EXPECT_EQ(r.rows[0].scenes, 1);
  EXPECT_THROW(run_closed_loop(scenes, config({"imap"})), Error);
  EXPECT_THROW(run_closed_loop(scenes, config({})), Error);
}

}  // namespace
}  // namespace imapsim::apps::eval
