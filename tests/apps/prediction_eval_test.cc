// The prediction table's scoring, bootstrap and predictors (apps/eval).
#include <gtest/gtest.h>

#include <cmath>

#include "agents/imap/model_io.h"
#include "env/io/scenario_dir.h"
#include "learning/torch_unicycle.h"
#include "apps/eval/prediction_eval.h"
#include "env/core/error.h"
#include "tests/support/test_data.h"

namespace imapsim::eval {
namespace {

constexpr int kCurrent = 10, kHorizon = 30, kSteps = kCurrent + 1 + kHorizon;

// Three agents driving straight along +x at constant speed: 0 = ego (from the origin), 1 at
// y = 5 m, 2 at y = -5 m. Speeds 10, 0.5 and 8 m/s.
learning::SceneTensors straight_scene() {
  learning::SceneTensors s;
  const float speed[3] = {10.0f, 0.5f, 8.0f}, y[3] = {0.0f, 5.0f, -5.0f};
  s.states = torch::zeros({1, 3, kSteps, learning::kStateDim});
  s.valid = torch::ones({1, 3, kSteps});
  s.attr = torch::zeros({1, 3, learning::kAgentAttrDim});
  for (int a = 0; a < 3; ++a)
    for (int t = 0; t < kSteps; ++t) {
      auto st = s.states[0][a][t];
      st[learning::kX] = speed[a] * 0.1f * (t - kCurrent);
      st[learning::kY] = y[a];
      st[learning::kCos] = 1.0f;
      st[learning::kSpeed] = speed[a];
    }
  s.map_points = torch::zeros({1, 1, 2, learning::kMapPointDim});
  s.map_mask = torch::zeros({1, 1, 2});
  return s;
}

torch::Tensor logged_future(const learning::SceneTensors& s) {
  return s.states.narrow(2, kCurrent + 1, kHorizon).narrow(-1, 0, 2).clone();
}

TEST(PredictionMetrics, PerfectPredictionScoresZeroAndSelectsColumns) {
  const auto s = straight_scene();
  std::vector<SceneSums> sums(1);
  const int rows[] = {0};
  accumulate_errors(s, logged_future(s), kCurrent, rows, {}, sums);
  EXPECT_EQ(sums[0][kEgo].count, 1);
  EXPECT_EQ(sums[0][kOthers].count, 2);
  EXPECT_EQ(sums[0][kMoving].count, 1);  // agent 1 drives at 0.5 m/s
  EXPECT_EQ(sums[0][kOthers].fde, 0.0);
}

TEST(PredictionMetrics, ConstantOffsetGivesThatError) {
  const auto s = straight_scene();
  auto pred = logged_future(s);
  pred.select(-1, 1) += 2.0f;  // 2 m to the side at every step
  std::vector<SceneSums> sums(1);
  const int rows[] = {0};
  accumulate_errors(s, pred, kCurrent, rows, {}, sums);
  const auto m = column_mean(sums, kOthers);
  EXPECT_NEAR(m.ade, 2.0, 1e-6);
  EXPECT_NEAR(m.fde, 2.0, 1e-6);
}

TEST(PredictionMetrics, OthersNeedTheWholeWindowTheEgoOnlyTheFuture) {
  auto s = straight_scene();
  s.valid[0][0][0] = 0.0f;  // ego missing at the first history step: still scored
  s.valid[0][2][3] = 0.0f;  // agent 2 missing in its history: not an "other"
  std::vector<SceneSums> sums(1);
  const int rows[] = {0};
  accumulate_errors(s, logged_future(s), kCurrent, rows, {}, sums);
  EXPECT_EQ(sums[0][kEgo].count, 1);
  EXPECT_EQ(sums[0][kOthers].count, 1);
  s.valid[0][0][kSteps - 1] = 0.0f;  // ego missing at the last future step: not scored
  std::vector<SceneSums> again(1);
  accumulate_errors(s, logged_future(s), kCurrent, rows, {}, again);
  EXPECT_EQ(again[0][kEgo].count, 0);
}

TEST(PredictionMetrics, NonFinitePredictionIsAnErrorNamingTheAgent) {
  const auto s = straight_scene();
  auto pred = logged_future(s);
  pred[0][2][4][0] = NAN;
  std::vector<SceneSums> sums(1);
  const int rows[] = {0};
  try {
    accumulate_errors(s, pred, kCurrent, rows, {}, sums);
    FAIL() << "expected an error";
  } catch (const imapsim::Error& e) {
    EXPECT_NE(std::string(e.what()).find("agent 2"), std::string::npos) << e.what();
  }
}

TEST(PredictionMetrics, PerGroupColumnsSplitTheMovingEgoOnLaneOthersAndPedestrians) {
  auto s = straight_scene();
  s.attr[0][1][2 + static_cast<int>(AgentType::kPedestrian)] = 1.0f;  // slow agent 1 walks
  std::vector<SceneSums> sums(1);
  const int rows[] = {0};
  const std::uint8_t on_lane[] = {0, 0, 1};  // agent 2 ends on the lane map
  accumulate_errors(s, logged_future(s), kCurrent, rows, {}, sums, on_lane);
  EXPECT_EQ(sums[0][kEgoMoving].count, 1);      // the ego drives at 10 m/s
  EXPECT_EQ(sums[0][kPedestrians].count, 1);    // pedestrians are scored whatever their speed
  EXPECT_EQ(sums[0][kMovingOnLane].count, 1);   // agent 2: moving, on the lane map
  EXPECT_EQ(sums[0][kMovingOffLane].count, 0);  // agent 1 is not moving
  // The ego standing still is not a moving ego; without lane flags the split stays empty.
  s.states.select(1, 0).select(-1, learning::kSpeed).fill_(0.0f);
  std::vector<SceneSums> again(1);
  accumulate_errors(s, logged_future(s), kCurrent, rows, {}, again);
  EXPECT_EQ(again[0][kEgo].count, 1);
  EXPECT_EQ(again[0][kEgoMoving].count, 0);
  EXPECT_EQ(again[0][kMovingOnLane].count + again[0][kMovingOffLane].count, 0);
  const std::uint8_t too_few[] = {1};
  EXPECT_THROW(accumulate_errors(s, logged_future(s), kCurrent, rows, {}, again, too_few), imapsim::ContractError);
}

TEST(PredictionMetrics, EndsOnLaneMeansWithinTheCoverageOfALaneCentreLine) {
  Scenario sc;
  sc.num_steps = 2;
  std::vector<Polyline> lines(2);
  lines[0].type = RoadType::kLane, lines[0].points_m = {{0.0, 0.0}, {100.0, 0.0}};
  lines[1].type = RoadType::kRoadEdge, lines[1].points_m = {{0.0, 6.0}, {100.0, 6.0}};
  sc.road_graph = RoadGraph(std::move(lines));
  Track tr;
  tr.position_m = {{10.0, 1.5}, {20.0, 5.9}};
  tr.velocity_mps = {{0.0, 0.0}, {0.0, 0.0}};
  tr.heading_rad = {0.0, 0.0};
  tr.valid = {1, 1};
  sc.tracks = {tr};
  const SelectionConfig sel;  // 2 m
  EXPECT_TRUE(ends_on_lane(sc, 0, 0, sel));
  EXPECT_FALSE(ends_on_lane(sc, 0, 1, sel));  // 5.9 m from the lane, 0.1 m from a road edge
  EXPECT_FALSE(ends_on_lane(sc, 1, 0, sel));  // no such track
  sc.tracks[0].valid[0] = 0;
  EXPECT_FALSE(ends_on_lane(sc, 0, 0, sel));  // absent at that step
}

TEST(Predictors, ConstantVelocityIsExactOnStraightConstantSpeedMotion) {
  const auto s = straight_scene();
  auto cv = make_row_predictor(table_rows().front());
  learning::PredictionScene scene;
  scene.scene = s;
  scene.current = kCurrent;
  cv->prepare(scene, kHorizon);
  const auto pred = cv->predict_all().states.narrow(-1, learning::kX, 2);
  EXPECT_LT((pred - logged_future(s)).abs().max().item<float>(), 1e-4);
}

TEST(Bootstrap, IntervalsBracketTheMeanAndIdenticalRowsDifferByZero) {
  std::vector<SceneSums> a(5);
  for (int i = 0; i < 5; ++i) a[i][kOthers] = {1.0 * i, 2.0 * i, 1};
  const SceneBootstrap boot(5, 500, 3);
  const auto ci = boot.interval(a, kOthers, true);
  const double mean = column_mean(a, kOthers).fde;
  EXPECT_LT(ci.lo, mean);
  EXPECT_GT(ci.hi, mean);
  const auto d = boot.paired_difference(a, a, kOthers, true);
  EXPECT_EQ(d.lo, 0.0);
  EXPECT_EQ(d.hi, 0.0);
  // A row better by exactly 0.5 m in every scene: the paired interval is that, with no width.
  auto b = a;
  for (auto& s : b) s[kOthers].fde -= 0.5;
  const auto d2 = boot.paired_difference(b, a, kOthers, true);
  EXPECT_NEAR(d2.lo, -0.5, 1e-12);
  EXPECT_NEAR(d2.hi, -0.5, 1e-12);
}

TEST(Bootstrap, SameSeedSameIntervals) {
  std::vector<SceneSums> a(7);
  for (int i = 0; i < 7; ++i) a[i][kMoving] = {0.3 * i * i, 1.0 + i, 1 + i};
  const SceneBootstrap x(7, 200, 11), y(7, 200, 11);
  EXPECT_EQ(x.interval(a, kMoving, false).lo, y.interval(a, kMoving, false).lo);
  EXPECT_EQ(x.interval(a, kMoving, false).hi, y.interval(a, kMoving, false).hi);
}

// The whole row on real scenes: a random (untrained) IMAP model and CV over the same windows,
// the JSON carries the keys, and rows share the agent selection.
TEST(PredictionEval, RowsOnRealScenesShareTheSelection) {
  torch::manual_seed(0);
  imap::ImapConfig mc;
  mc.variant = imap::Variant::kMap;
  imap::ImapNet net(mc);
  const auto file = testing::temp_dir() / "random_map.pt";
  imap::save_model(file, net, learning::WindowConfig{});
  auto scenes = load_scenario_dir(testing::shared_data_dir() / "womd" / "val", 2);
  PredictionEvalConfig config;
  config.all_windows = true;
  config.batch_size = 16;
  const auto data = evaluation_windows(std::move(scenes), config);
  ASSERT_GT(data.size(), 40u);  // two 91-step scenes, start steps 10..60
  PredictionReport report;
  report.scenes = static_cast<int>(data.num_scenes());
  report.windows = static_cast<long>(data.size());
  RowResult cv_row, imap_row;
  cv_row.spec = table_rows().front();
  imap_row.spec = table_rows().back();
  auto cv = make_row_predictor(table_rows().front());
  auto policy = make_row_predictor(table_rows().back(), file);
  EXPECT_TRUE(policy->uses_map());
  EXPECT_EQ(policy->name(), "imap");
  EXPECT_THROW(make_row_predictor(table_rows()[1], file), Error) << "an IMAP file is no SAMPP model";
  evaluate_row(*cv, data, config, cv_row);
  evaluate_row(*policy, data, config, imap_row);
  cv_row.available = imap_row.available = true;
  for (int c = 0; c < kNumColumns; ++c) {
    EXPECT_EQ(column_mean(cv_row.sums, static_cast<Column>(c)).count,
              column_mean(imap_row.sums, static_cast<Column>(c)).count);
  }
  EXPECT_GT(column_mean(cv_row.sums, kOthers).count, 0);
  // Real WOMD scenes have lanes: every moving other is on or off the lane map, most on it.
  const long on = column_mean(cv_row.sums, kMovingOnLane).count, off = column_mean(cv_row.sums, kMovingOffLane).count;
  EXPECT_EQ(on + off, column_mean(cv_row.sums, kMoving).count);
  EXPECT_GT(on, off);
  EXPECT_GT(column_mean(cv_row.sums, kOthers).fde, 0.0);
  EXPECT_NE(column_mean(cv_row.sums, kOthers).fde, column_mean(imap_row.sums, kOthers).fde);
  report.rows = {cv_row, imap_row};
  RowResult missing;
  missing.spec = table_rows()[1];
  missing.note = "sampp.pt not found";
  report.rows.insert(report.rows.begin() + 1, missing);
  // A row whose ego future is an input (SAMPP*(plan)) reports no ego error, not a perfect one.
  RowResult given = cv_row;
  given.spec = table_rows()[2];
  ASSERT_TRUE(given.spec.ego_future_is_input);
  report.rows.push_back(given);
  const SceneBootstrap boot(report.scenes, 100, 0);
  const auto j = report_json(report, boot);
  ASSERT_EQ(j["rows"].size(), 4u);
  EXPECT_TRUE(j["rows"][3]["fde_ego"].is_null());
  EXPECT_TRUE(j["rows"][3]["fde_ego_moving"].is_null());
  EXPECT_FALSE(j["rows"][3]["fde_others"].is_null());
  EXPECT_FALSE(j["rows"][0]["fde_ego"].is_null());
  for (const char* key : {"model", "ade_ego", "fde_ego", "ade_others", "fde_others", "ade_others_moving",
                          "fde_others_moving", "fde_ego_moving", "fde_others_moving_on_lane",
                          "fde_others_moving_off_lane", "fde_pedestrians"})
    for (const auto& row : j["rows"]) EXPECT_TRUE(row.contains(key)) << key;
  EXPECT_TRUE(j["rows"][1]["fde_others"].is_null());
  EXPECT_EQ(j["rows"][2]["paired_vs"], "cv");  // compared with the nearest available row above
  const std::string text = format_report(report, boot);
  EXPECT_NE(text.find("+NLLS"), std::string::npos) << text;
  EXPECT_NE(text.find("n/a: sampp.pt not found"), std::string::npos) << text;
  EXPECT_NE(text.find("Per group"), std::string::npos) << text;
  EXPECT_NE(text.find("input (given)"), std::string::npos) << text;
}

}  // namespace
}  // namespace imapsim::eval
