#include "env/io/scenario_summary.h"

#include <gtest/gtest.h>

#include "env/io/scenario_loader.h"
#include "tests/env/io/womd_test_scene.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

TEST(ScenarioSummary, OneLineWithCounts) {
  const Scenario s = parse_womd_json(testing::small_womd_scene().dump(), "mem.json");
  EXPECT_EQ(summarize_scenario(s),
            "small_scene.json: agents 4 (3 veh, 1 ped, 0 cyc), valid vehicles @10: 3, roads 3 (lane 1, "
            "road_edge 1, stop_sign 1), lights 1, steps 91, ego 3 (sdc_track_index)");
}

TEST(ScenarioSummary, InvalidVehiclesAndCentroidRule) {
  nlohmann::json scene = testing::small_womd_scene(11);
  scene.erase("metadata");
  scene["objects"][1]["valid"][10] = false;
  const Scenario s = parse_womd_json(scene.dump(), "mem.json");
  const std::string line = summarize_scenario(s);
  EXPECT_NE(line.find("valid vehicles @10: 2,"), std::string::npos) << line;
  EXPECT_NE(line.find("steps 11, ego 0 (nearest-to-centroid)"), std::string::npos) << line;
}

TEST(ScenarioSummary, ShippedDemoScene) {
  const Scenario s = load_scenario(testing::source_dir() / "scenarios/womd/tfrecord-00132-of-00150_246.json.gz");
  const std::string line = summarize_scenario(s);
  EXPECT_NE(line.find("agents 14 (14 veh, 0 ped, 0 cyc)"), std::string::npos) << line;
  EXPECT_NE(line.find("roads 444 (lane 267,"), std::string::npos) << line;
  EXPECT_NE(line.find("ego 13 (sdc_track_index)"), std::string::npos) << line;
}

}  // namespace
}  // namespace imapsim
