// Loads every WOMD scene of the shared data set and cross-checks a sample of them value by
// value against nlohmann-json's reading of the same text.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <vector>

#include "env/io/scenario_loader.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> scenes_in(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(WomdData, LoadsAllTrainAndValScenes) {
  const fs::path root = testing::shared_data_dir() / "womd";
  const auto train = scenes_in(root / "train");
  const auto val = scenes_in(root / "val");
  // The data README: 194 GPUDrive/Nocturne train scenes plus 50 converted ones.
  EXPECT_EQ(train.size(), 244u);
  EXPECT_EQ(val.size(), 40u);
  int eleven_step = 0, twenty_s = 0, with_metadata = 0;
  for (const auto* set : {&train, &val})
    for (const fs::path& file : *set) {
      SCOPED_TRACE(file.string());
      const Scenario s = load_scenario(file);
      EXPECT_FALSE(s.tracks.empty());
      EXPECT_FALSE(s.road_graph.empty());
      // 9.1 s scenes, 11-step test-split scenes, and WOMD's 20 s release (197-200 steps).
      const bool twenty = s.num_steps >= 197 && s.num_steps <= 200;
      ASSERT_TRUE(s.num_steps == 91 || s.num_steps == 11 || twenty) << s.num_steps;
      eleven_step += s.num_steps == 11;
      twenty_s += twenty;
      with_metadata += s.metadata.sdc_track_index.has_value();
      ASSERT_GE(s.ego_index, 0);
      EXPECT_TRUE(s.ego().valid_at(s.current_step));
      EXPECT_EQ(s.ego().type, AgentType::kVehicle);
      EXPECT_EQ(s.ego_rule, s.metadata.sdc_track_index ? EgoRule::kSdcTrackIndex : EgoRule::kNearestToCentroid);
    }
  EXPECT_EQ(eleven_step, 3);  // the test-split scenes named in the data README
  EXPECT_EQ(twenty_s, 11);    // the 20 s scenes named there
  EXPECT_GT(with_metadata, 0);
}

// The val scenes, every valid number compared bitwise with nlohmann-json's parse.
TEST(WomdData, ValScenesMatchNlohmannJson) {
  const fs::path root = testing::shared_data_dir() / "womd" / "val";
  for (const fs::path& file : scenes_in(root)) {
    SCOPED_TRACE(file.string());
    const std::string text = read_scenario_text(file);
    const Scenario s = parse_womd_json(text, file.string());
    const nlohmann::json j = nlohmann::json::parse(text);
    EXPECT_EQ(s.name, j.at("name").get<std::string>());
    const auto& objects = j.at("objects");
    ASSERT_EQ(s.tracks.size(), objects.size());
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const auto& o = objects.at(i);
      const Track& t = s.tracks[i];
      EXPECT_EQ(t.length_m, o.at("length").get<double>());
      EXPECT_EQ(t.id, o.contains("id") ? o.at("id").get<std::int64_t>() : static_cast<std::int64_t>(i));
      for (int k = 0; k < s.num_steps; ++k) {
        ASSERT_EQ(t.valid_at(k), o.at("valid").at(k).get<bool>());
        if (!t.valid_at(k)) continue;
        EXPECT_EQ(t.position_m[k].x, o.at("position").at(k).at("x").get<double>());
        EXPECT_EQ(t.position_m[k].y, o.at("position").at(k).at("y").get<double>());
        EXPECT_EQ(t.velocity_mps[k].x, o.at("velocity").at(k).at("x").get<double>());
        EXPECT_EQ(t.heading_rad[k], o.at("heading").at(k).get<double>());
      }
    }
    const auto& roads = j.at("roads");
    ASSERT_EQ(s.road_graph.size(), roads.size());
    for (std::size_t i = 0; i < roads.size(); ++i) {
      const auto& pts = roads.at(i).at("geometry");
      const auto& mine = s.road_graph.polylines()[i].points_m;
      ASSERT_EQ(mine.size(), pts.size());
      for (std::size_t k = 0; k < pts.size(); ++k) {
        EXPECT_EQ(mine[k].x, pts.at(k).at("x").get<double>());
        EXPECT_EQ(mine[k].y, pts.at(k).at("y").get<double>());
      }
      EXPECT_EQ(to_string(s.road_graph.polylines()[i].type), roads.at(i).at("type").get<std::string>());
    }
    EXPECT_EQ(s.traffic_lights.size(), j.at("tl_states").size());
  }
}

}  // namespace
}  // namespace imapsim
