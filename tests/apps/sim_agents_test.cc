// The Waymo Sim Agents realism metric (apps/eval/sim_agents_*): every feature on hand-built scenes
// with analytic answers, the estimators on known samples, the score ordering (the log itself beats
// a shifted copy of it), and shards merged equal to the unsharded table on real scenes.
#include <gtest/gtest.h>

#include <cmath>

#include "apps/eval/sim_agents_chart.h"
#include "apps/eval/sim_agents_eval.h"
#include "env/core/error.h"
#include "env/io/scenario_loader.h"
#include "tests/support/scene_builder.h"
#include "tests/support/test_data.h"

namespace imapsim::apps::eval::sim_agents {
namespace {

using imapsim::testing::straight_track;

constexpr double kDt = 0.1;

double at(const RolloutFeatures& f, Feature feature, int object, int s) {
  return f.value[static_cast<int>(feature)][f.at(object, s)];
}

Polyline line(std::int64_t id, RoadType type, std::vector<Vec2> points) {
  Polyline p;
  p.id = id, p.type = type, p.points_m = std::move(points);
  return p;
}

// A road between y = -5 and y = +5 along x; both edges keep the road on their left, as WOMD's do.
Scenario two_edge_road(std::vector<Track> tracks) {
  Scenario s;
  s.name = "synthetic";
  s.num_steps = static_cast<int>(tracks.front().valid.size());
  s.tracks = std::move(tracks);
  s.road_graph = RoadGraph({line(1, RoadType::kRoadEdge, {{-200, -5}, {200, -5}}),
                            line(2, RoadType::kRoadEdge, {{200, 5}, {-200, 5}}),
                            line(3, RoadType::kLane, {{-200, 0}, {0, 0}}), line(4, RoadType::kLane, {{0, 0}, {200, 0}})});
  s.metadata.sdc_track_index = 0;
  choose_ego(s);
  return s;
}

Trajectories trajectories_of(const Scenario& s) {
  std::vector<int> all;
  for (int i = 0; i < static_cast<int>(s.tracks.size()); ++i) all.push_back(i);
  return logged_trajectories(s, all, s.num_steps);
}

TEST(SimAgentsFeatures, KinematicsAreCentralDifferences) {
  // Speed 10 m/s, then braking at 2 m/s^2 from step 40; turning at 0.3 rad/s throughout.
  Track t = straight_track(0, 0, 0, 10);
  double x = 0, v = 10;
  for (int k = 0; k < 91; ++k) {
    t.heading_rad[k] = 0.3 * kDt * k;
    t.position_m[k] = {x, 0};
    if (k >= 40) v -= 2.0 * kDt;
    x += v * kDt;
  }
  const Scenario s = two_edge_road({t});
  const Trajectories tr = trajectories_of(s);
  const SceneMap map(s);
  const std::vector<int> eval{0};
  const RolloutFeatures f = compute_features(tr, tr, eval, 11, map, kDt);
  ASSERT_EQ(f.num_steps, 80);
  EXPECT_NEAR(at(f, Feature::kLinearSpeed, 0, 0), 10.0, 1e-9);       // step 11
  EXPECT_NEAR(at(f, Feature::kAngularSpeed, 0, 0), 0.3, 1e-9);
  EXPECT_NEAR(at(f, Feature::kAngularAcceleration, 0, 10), 0.0, 1e-6);
  EXPECT_NEAR(at(f, Feature::kLinearAcceleration, 0, 50), -2.0, 1e-6);  // step 61, well into braking
  EXPECT_TRUE(std::isnan(at(f, Feature::kLinearSpeed, 0, 79)));        // no step after the window
  EXPECT_TRUE(std::isnan(at(f, Feature::kLinearAcceleration, 0, 79)));
  EXPECT_DOUBLE_EQ(f.ade_m[0], 0.0);
}

TEST(SimAgentsFeatures, DistanceTimeToCollisionAndCollision) {
  // Boxes 4.8 x 2 m in one lane: the follower at 15 m/s, its leader 20 m ahead (centres) at 5 m/s,
  // a third car overlapping a fourth by 0.5 m far away.
  const Track follower = straight_track(0, 0, 0, 15), leader = straight_track(1, 20, 0, 5);
  const Track a = straight_track(2, -100, 0, 0), b = straight_track(3, -95.7, 0, 0);
  const Scenario s = two_edge_road({follower, leader, a, b});
  const Trajectories tr = trajectories_of(s);
  const SceneMap map(s);
  const std::vector<int> eval{0, 1, 2};
  const RolloutFeatures f = compute_features(tr, tr, eval, 11, map, kDt);
  // At step 11 the gap is 20 + (5 - 15) * 0.1 - 4.8 = 14.2 m, closing at 10 m/s.
  EXPECT_NEAR(at(f, Feature::kDistanceToNearestObject, 0, 0), 14.2, 1e-6);
  EXPECT_NEAR(at(f, Feature::kTimeToCollision, 0, 0), 1.42, 1e-6);
  EXPECT_EQ(at(f, Feature::kCollision, 0, 0), 0.0);
  // Nobody ahead of the leader: the maximum TTC.
  EXPECT_DOUBLE_EQ(at(f, Feature::kTimeToCollision, 1, 0), kMaxTimeToCollisionS);
  // Overlapping boxes: distance minus the penetration depth, a collision.
  EXPECT_NEAR(at(f, Feature::kDistanceToNearestObject, 2, 0), -0.5, 1e-6);
  EXPECT_EQ(at(f, Feature::kCollision, 2, 0), 1.0);
  // 1.42 s later the follower (at constant speed in this log) has closed the gap: collision.
  EXPECT_LT(at(f, Feature::kDistanceToNearestObject, 0, 20), 0.0);
  EXPECT_EQ(at(f, Feature::kCollision, 0, 20), 1.0);
}

TEST(SimAgentsFeatures, FollowingNeedsAlignmentAndLateralOverlap) {
  // A car 20 m ahead but one lane over (4 m to the side) is not followed; one ahead heading the
  // other way (yaw difference pi) is not either.
  Track follower = straight_track(0, 0, 0, 15), side = straight_track(1, 20, 4, 0), opposite = straight_track(2, 30, 0, 0);
  for (auto& h : opposite.heading_rad) h = 3.14159;
  const Scenario s = two_edge_road({follower, side, opposite});
  const Trajectories tr = trajectories_of(s);
  const SceneMap map(s);
  const std::vector<int> eval{0};
  const RolloutFeatures f = compute_features(tr, tr, eval, 11, map, kDt);
  EXPECT_DOUBLE_EQ(at(f, Feature::kTimeToCollision, 0, 0), kMaxTimeToCollisionS);
}

TEST(SimAgentsFeatures, SignedRoadEdgeDistanceAndOffroad) {
  // A 4.8 x 2 m car parked at y = 0 (corners at y = +-1: 4 m inside both edges) and one at
  // y = 5.5 (its outer corners 1.5 m beyond the upper edge).
  const Scenario s = two_edge_road({straight_track(0, 0, 0, 0), straight_track(1, 0, 5.5, 0)});
  const Trajectories tr = trajectories_of(s);
  const SceneMap map(s);
  const std::vector<int> eval{0, 1};
  const RolloutFeatures f = compute_features(tr, tr, eval, 11, map, kDt);
  EXPECT_NEAR(at(f, Feature::kDistanceToRoadEdge, 0, 0), -4.0, 1e-9);
  EXPECT_EQ(at(f, Feature::kOffroad, 0, 0), 0.0);
  EXPECT_NEAR(at(f, Feature::kDistanceToRoadEdge, 1, 0), 1.5, 1e-9);
  EXPECT_EQ(at(f, Feature::kOffroad, 1, 0), 1.0);
}

TEST(SimAgentsFeatures, RoadEdgeSignAtAConvexCorner) {
  // A square road [0, 10]^2, counterclockwise (road on the left). A point beyond a corner,
  // outside both edges' lines, is offroad; one inside is on the road.
  RoadGraph g({line(1, RoadType::kRoadEdge, {{0, 0}, {10, 0}, {10, 10}, {0, 10}, {0, 0}})});
  const RoadEdges edges(g);
  EXPECT_NEAR(edges.signed_distance({11, -1}), std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(edges.signed_distance({9, 1}), -1.0, 1e-9);
  EXPECT_NEAR(edges.signed_distance({5, 12}), 2.0, 1e-9);
  EXPECT_NEAR(edges.signed_distance({-3, 5}), 3.0, 1e-9);
}

Track crossing_car() {
  // Approaching the stop point at x = 0 at 10 m/s: at x = -0.5 at step 20, past it at step 21.
  Track t = straight_track(0, -10.5, 0, 10);
  return t;
}

TEST(SimAgentsFeatures, RunningARedLight) {
  for (const bool red : {true, false}) {
    Scenario s = two_edge_road({crossing_car()});
    TrafficLight light;
    light.lane_id = 4;  // the lane that starts at the stop point
    light.stop_point_m = {0, 0};
    light.state.assign(91, red ? SignalState::kStop : SignalState::kGo);
    s.traffic_lights.push_back(light);
    const Trajectories tr = trajectories_of(s);
    const SceneMap map(s);
    EXPECT_EQ(map.fences.exact(), 1);
    const std::vector<int> eval{0};
    const RolloutFeatures f = compute_features(tr, tr, eval, 11, map, kDt);
    for (int step = 0; step < 80; ++step)
      EXPECT_EQ(at(f, Feature::kTrafficLightViolation, 0, step), red && step + 11 == 21 ? 1.0 : 0.0)
          << "step " << step + 11 << (red ? " red" : " green");
  }
}

TEST(SimAgentsFeatures, SignalsWithoutLaneIdsAreTiedByPosition) {
  // The exported JSON numbers lanes by position, so a signal's lane id may name no lane near it:
  // it is tied to the lanes that start or end at its stop point instead.
  Scenario s = two_edge_road({crossing_car()});
  TrafficLight light;
  light.lane_id = 118;
  light.stop_point_m = {0, 0};
  light.state.assign(91, SignalState::kStop);
  s.traffic_lights.push_back(light);
  TrafficLight far = light;
  far.stop_point_m = {0, 50};  // near no lane
  s.traffic_lights.push_back(far);
  const Trajectories tr = trajectories_of(s);
  const SceneMap map(s);
  EXPECT_EQ(map.fences.exact(), 0);
  EXPECT_EQ(map.fences.by_position(), 1);
  EXPECT_EQ(map.fences.untied(), 1);
  const std::vector<int> eval{0};
  const RolloutFeatures f = compute_features(tr, tr, eval, 11, map, kDt);
  EXPECT_EQ(at(f, Feature::kTrafficLightViolation, 0, 21 - 11), 1.0);
}

TEST(SimAgentsEstimators, HistogramOnKnownSamples) {
  const FeatureConfig& speed = config_of(Feature::kLinearSpeed);  // [0, 25], 10 bins, 0.1
  EXPECT_EQ(histogram_bin(speed, 0.0), 0);
  EXPECT_EQ(histogram_bin(speed, 2.49), 0);
  EXPECT_EQ(histogram_bin(speed, 2.51), 1);
  EXPECT_EQ(histogram_bin(speed, 25.0), 9);
  EXPECT_EQ(histogram_bin(speed, 99.0), 9);   // clipped
  EXPECT_EQ(histogram_bin(speed, -3.0), 0);
  EXPECT_EQ(histogram_bin(speed, std::nan("")), -1);
  BinCounts c(speed);
  c.add(speed, 1.0);
  c.add(speed, 1.5, 2.0);  // weight 2
  c.add(speed, 3.0);
  c.add(speed, std::nan(""));  // skipped
  EXPECT_DOUBLE_EQ(c.total, 4.0);
  EXPECT_NEAR(c.log_prob(speed, 2.0), std::log((3.0 + 0.1) / (4.0 + 1.0)), 1e-12);
  EXPECT_NEAR(c.log_prob(speed, 20.0), std::log(0.1 / 5.0), 1e-12);
}

TEST(SimAgentsEstimators, MetametricWeightsSumToOne) {
  std::array<double, kNumFeatures> ones;
  ones.fill(1.0);
  EXPECT_NEAR(metametric(ones), 1.0, 1e-12);
  std::array<double, kNumFeatures> l{};
  l[static_cast<int>(Feature::kCollision)] = 1.0;
  EXPECT_NEAR(metametric(l), 0.25, 1e-12);
  EXPECT_NEAR(buckets(l)[static_cast<int>(Bucket::kInteractive)], 0.25 / 0.45, 1e-12);
  EXPECT_NEAR(buckets(l)[static_cast<int>(Bucket::kKinematic)], 0.0, 1e-12);
}

TEST(SimAgentsScore, TheLogScoresHigherThanAShiftedCopy) {
  const Scenario s = two_edge_road({straight_track(0, 0, -2, 12), straight_track(1, 20, -2, 8), straight_track(2, 0, 2, 10)});
  const Trajectories log = trajectories_of(s);
  const SceneMap map(s);
  const std::vector<int> eval{0, 1, 2};
  const RolloutFeatures log_f = compute_features(log, log, eval, 11, map, kDt);
  Trajectories shifted = log;
  for (int i = 0; i < shifted.num_objects; ++i)
    for (int t = 11; t < shifted.num_steps; ++t) {
      shifted.y[shifted.at(i, t)] += 3.5;                     // one edge closer, toward each other
      shifted.x[shifted.at(i, t)] += 0.3 * (t - 10) * (i + 1);  // and faster
    }
  const RolloutFeatures shifted_f = compute_features(shifted, log, eval, 11, map, kDt);
  const std::vector<RolloutFeatures> same{log_f}, other{shifted_f};
  const std::vector<int> copies{32};
  const SceneScore a = score_scene(log_f, same, copies), b = score_scene(log_f, other, copies);
  EXPECT_GT(a.metametric, b.metametric + 0.05);
  // Not 1: a histogram over the object's own steps gives each logged value the share of time the
  // log spends in its bin (the reason WOSAC scores the log itself near 0.8, not 1).
  EXPECT_LT(a.metametric, 1.0);
  EXPECT_DOUBLE_EQ(a.min_ade_m, 0.0);
  EXPECT_GT(b.min_ade_m, 0.5);
  for (int f = 0; f < kNumFeatures; ++f) EXPECT_GE(a.likelihood[f], b.likelihood[f] - 1e-12) << kWosac2025[f].name;
  // A deterministic rollout counted 32 times equals 32 identical rollouts.
  const std::vector<RolloutFeatures> many(32, shifted_f);
  const std::vector<int> ones(32, 1);
  const SceneScore c = score_scene(log_f, many, ones);
  EXPECT_NEAR(c.metametric, b.metametric, 1e-12);
  EXPECT_THROW(score_scene(log_f, other, std::vector<int>{1, 2}), Error);
}

TEST(SimAgentsEval, ParsesControllerEntries) {
  const auto rows = parse_controllers({"log_replay", "imap", "imap_sample=models/imap_interact.pt"}, "models/imap_map.pt");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].label, "imap (imap_map)");
  EXPECT_EQ(rows[1].model, "models/imap_map.pt");
  EXPECT_FALSE(rows[1].stochastic);
  EXPECT_EQ(rows[2].controller, "imap");
  EXPECT_TRUE(rows[2].stochastic);
  EXPECT_EQ(rows[2].label, "imap_sample (imap_interact)");
  EXPECT_THROW(parse_controllers({"idm=foo.pt"}, ""), Error);
  EXPECT_THROW(parse_controllers({"idm", "idm"}, ""), Error);
  EXPECT_THROW(parse_controllers({}, ""), Error);
}

std::vector<Scenario> val_scenes(int n) {
  LoadOptions options;
  options.max_scenes = n;
  return load_scenarios((imapsim::testing::shared_data_dir() / "womd" / "val").string(), options);
}

SimAgentsConfig quick_config(std::vector<std::string> controllers) {
  SimAgentsConfig c;
  c.controllers = parse_controllers(controllers, "");
  c.rollouts = 32;
  c.threads = 2;
  return c;
}

TEST(SimAgentsEval, LogReplayIsMoreRealisticThanConstantVelocityOnRealScenes) {
  const auto scenes = val_scenes(6);
  const auto report = run_sim_agents(scenes, quick_config({"log_replay", "constant_velocity"}));
  ASSERT_EQ(report.rows.size(), 2u);
  const auto& log = report.rows[0].scenes;
  const auto& cv = report.rows[1].scenes;
  ASSERT_GE(log.size(), 3u);  // the short test-split file among the first six is skipped
  int skipped = 0;
  for (const auto& n : report.notes) skipped += !n.skipped.empty();
  EXPECT_EQ(static_cast<int>(report.notes.size()) - skipped, static_cast<int>(log.size()));
  for (std::size_t k = 0; k < log.size(); ++k) {
    EXPECT_GT(log[k].metametric, cv[k].metametric) << log[k].scene;
    EXPECT_NEAR(log[k].min_ade_m, 0.0, 1e-9) << log[k].scene;
  }
  EXPECT_EQ(report.rows[0].rollouts_run, static_cast<long>(log.size()));  // deterministic: once per scene
  const std::string table = format_table(report, table_json(report, {}));
  EXPECT_NE(table.find("constant_velocity"), std::string::npos);
  EXPECT_NE(table.find("log_replay"), std::string::npos);
  const BarChart chart = realism_chart(report, table_json(report, {}));
  EXPECT_EQ(chart.series.size(), 2u);
  EXPECT_EQ(chart.categories.size(), 4u);
}

TEST(SimAgentsEval, ShardsMergedEqualTheUnshardedTable) {
  const auto scenes = val_scenes(5);
  SimAgentsConfig c = quick_config({"constant_velocity", "idm"});
  const auto whole = run_sim_agents(scenes, c);
  std::vector<SimAgentsReport> parts;
  for (int i = 0; i < 3; ++i) {
    c.shard_index = i, c.shard_count = 3;
    // Through JSON, as `eval merge` reads the shards' files.
    parts.push_back(report_from_json(nlohmann::json::parse(report_json(run_sim_agents(scenes, c)).dump()), "shard"));
  }
  const auto merged = merge_reports(parts);
  auto without_times = [](nlohmann::json j) {
    for (auto& row : j["rows"]) row.erase("wall_s");
    return j.dump();
  };
  EXPECT_EQ(without_times(report_json(merged)), without_times(report_json(whole)));
  EXPECT_EQ(format_table(merged, table_json(merged, {})), format_table(whole, table_json(whole, {})));
  // A scene in two parts is an error.
  parts.push_back(parts.front());
  EXPECT_THROW(merge_reports(parts), Error);
}

TEST(SimAgentsEval, TheThreadCountDoesNotChangeTheScores) {
  const auto scenes = val_scenes(4);
  SimAgentsConfig c = quick_config({"idm"});
  c.threads = 1;
  const auto one = run_sim_agents(scenes, c);
  c.threads = 3;
  const auto three = run_sim_agents(scenes, c);
  nlohmann::json a = report_json(one), b = report_json(three);
  for (auto* j : {&a, &b})
    for (auto& row : (*j)["rows"]) row.erase("wall_s");
  EXPECT_EQ(a.dump(), b.dump());
}

TEST(SimAgentsEval, BadInputIsAnErrorNamingIt) {
  try {
    report_from_json(nlohmann::json{{"format", "other"}}, "x.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.json"), std::string::npos);
  }
  SimAgentsConfig c = quick_config({"idm"});
  c.shard_index = 2, c.shard_count = 2;
  EXPECT_THROW(run_sim_agents({}, c), Error);
}

}  // namespace
}  // namespace imapsim::apps::eval::sim_agents
