// The 15 scenes of womd_tfrecord/val.tfrecord, loaded natively, must equal the same scenes of
// womd/val/ loaded by the JSON loader (within float precision: the JSON export holds float32
// values, the protos float32 or float64 re-encodings of them).
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <fstream>

#include "env/core/error.h"
#include "env/io/scenario_loader.h"
#include "env/io/womd_tfrecord/womd_tfrecord.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> scene_names() {
  std::ifstream in(testing::shared_data_dir() / "womd_tfrecord" / "SCENES.txt");
  std::vector<std::string> names;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) names.push_back(line);
  return names;
}

// Float precision of a value of magnitude |v| stored as float32, with a little slack.
double tol(double v) { return 4.0 * FLT_EPSILON * std::max(1.0, std::abs(v)); }

void expect_vec_near(Vec2 a, Vec2 b, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, tol(b.x)) << what;
  EXPECT_NEAR(a.y, b.y, tol(b.y)) << what;
}

void expect_same(const Scenario& native, const Scenario& json) {
  const std::string ctx = native.source + " vs " + json.source;
  ASSERT_EQ(native.num_steps, json.num_steps) << ctx;
  EXPECT_EQ(native.current_step, json.current_step) << ctx;
  EXPECT_NEAR(native.dt_s, json.dt_s, 1e-9) << ctx;
  if (!json.scenario_id.empty()) {
    EXPECT_EQ(native.scenario_id, json.scenario_id) << ctx;
  }
  ASSERT_EQ(native.tracks.size(), json.tracks.size()) << ctx;
  for (std::size_t i = 0; i < json.tracks.size(); ++i) {
    const Track& a = native.tracks[i];
    const Track& b = json.tracks[i];
    const std::string tctx = ctx + " track " + std::to_string(i);
    EXPECT_EQ(a.id, b.id) << tctx;
    EXPECT_EQ(a.type, b.type) << tctx;
    EXPECT_EQ(a.valid, b.valid) << tctx;
    const bool ever_valid = std::find(b.valid.begin(), b.valid.end(), 1) != b.valid.end();
    if (ever_valid) {
      EXPECT_NEAR(a.length_m, b.length_m, tol(b.length_m)) << tctx;
      EXPECT_NEAR(a.width_m, b.width_m, tol(b.width_m)) << tctx;
    }
    // The proto carries no goal: the native reader uses the last valid position, which is
    // what the JSON export's goalPosition holds.
    ASSERT_EQ(a.goal_m.has_value(), b.goal_m.has_value()) << tctx;
    if (a.goal_m) expect_vec_near(*a.goal_m, *b.goal_m, tctx + " goal");
    for (int t = 0; t < json.num_steps; ++t) {
      if (!b.valid_at(t) || !a.valid_at(t)) continue;
      const std::string sctx = tctx + " step " + std::to_string(t);
      expect_vec_near(a.position_m[t], b.position_m[t], sctx + " position");
      expect_vec_near(a.velocity_mps[t], b.velocity_mps[t], sctx + " velocity");
      // The JSON heading is unwrapped, the proto's is not: compare the wrapped difference.
      EXPECT_NEAR(wrap_angle(a.heading_rad[t] - b.heading_rad[t]), 0.0,
                  tol(b.heading_rad[t]) + 1e-6)
          << sctx << " heading " << a.heading_rad[t] << " vs " << b.heading_rad[t];
    }
  }
  ASSERT_EQ(native.road_graph.size(), json.road_graph.size()) << ctx;
  for (std::size_t i = 0; i < json.road_graph.size(); ++i) {
    const Polyline& a = native.road_graph.polylines()[i];
    const Polyline& b = json.road_graph.polylines()[i];
    const std::string pctx = ctx + " road " + std::to_string(i);
    EXPECT_EQ(a.type, b.type) << pctx;
    ASSERT_EQ(a.points_m.size(), b.points_m.size()) << pctx;
    for (std::size_t k = 0; k < b.points_m.size(); ++k)
      expect_vec_near(a.points_m[k], b.points_m[k], pctx + " point " + std::to_string(k));
  }
  EXPECT_EQ(native.metadata.sdc_track_index, json.metadata.sdc_track_index) << ctx;
  EXPECT_EQ(native.metadata.tracks_to_predict, json.metadata.tracks_to_predict) << ctx;
  EXPECT_EQ(native.ego_index, json.ego_index) << ctx;
  EXPECT_EQ(native.ego_rule, json.ego_rule) << ctx;
  EXPECT_EQ(native.traffic_lights.size(), json.traffic_lights.size()) << ctx;
}

TEST(WomdTfRecordEquivalence, EverySceneMatchesItsJsonExport) {
  const fs::path data = testing::shared_data_dir();
  const auto names = scene_names();
  ASSERT_EQ(names.size(), 15u);
  const auto native = load_womd_tfrecord((data / "womd_tfrecord" / "val.tfrecord").string());
  ASSERT_EQ(native.size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    SCOPED_TRACE(names[i]);
    const Scenario json = load_scenario(data / "womd" / "val" / names[i]);
    expect_same(native[i], json);
  }
}

// The registry routes TFRecord specs (with selectors) to the native reader.
TEST(WomdTfRecordEquivalence, ScenarioLoaderAcceptsTfRecordSpecs) {
  const std::string path =
      (testing::shared_data_dir() / "womd_tfrecord" / "val.tfrecord").string();
  EXPECT_EQ(load_scenarios(path).size(), 15u);
  const auto one = load_scenarios(path + ":3");
  ASSERT_EQ(one.size(), 1u);
  const auto again = load_scenarios(path + "@" + one[0].scenario_id);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].name, one[0].name);
  const Scenario single = load_scenario(path + ":3");
  EXPECT_EQ(single.tracks.size(), one[0].tracks.size());
}

// A TFRecord whose first length byte is '{' (123) must still go to the TFRecord reader.
TEST(WomdTfRecordEquivalence, RegistryDoesNotMistakeTfRecordsForJson) {
  const auto path = testing::write_file(testing::temp_dir() / "brace.bin",
                                        frame_tfrecord(std::string(123, '\xff')));
  try {
    load_scenarios(path.string());
    FAIL() << "garbage record loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a parsable waymo.open_dataset.Scenario"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace imapsim
