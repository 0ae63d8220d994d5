// CommonRoad files through the scenario loader's registry: told apart by content (plain or
// gzip, any file name), and folders that mix formats.
#include <gtest/gtest.h>

#include <algorithm>

#include "env/io/scenario_loader.h"
#include "tests/env/io/commonroad/commonroad_test_doc.h"
#include "tests/env/io/womd_test_scene.h"
#include "tests/support/expect_error.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;

using testing::commonroad_test_doc;
using testing::error_of;
using testing::write_file;

TEST(CommonRoadRegistry, PlainAndGzipAreToldApartByContent) {
  const fs::path dir = testing::temp_dir();
  const std::string doc = commonroad_test_doc();
  const Scenario plain = load_scenario(write_file(dir / "scene.xml", doc));
  const Scenario gz = load_scenario(write_file(dir / "scene.xml.gz", testing::gzip_compress(doc)));
  const Scenario unnamed = load_scenario(write_file(dir / "scene.data", testing::gzip_compress(doc)));
  for (const Scenario* s : {&plain, &gz, &unnamed}) {
    EXPECT_EQ(s->name, "TEST_Small-1_1_T-1");
    ASSERT_EQ(s->tracks.size(), 4u);
    EXPECT_EQ(s->tracks[0].position_m, plain.tracks[0].position_m);
    EXPECT_EQ(s->road_graph.size(), plain.road_graph.size());
  }
  EXPECT_EQ(gz.source, (dir / "scene.xml.gz").string());
  const auto names = scenario_formats();
  EXPECT_NE(std::find_if(names.begin(), names.end(), [](const ScenarioFormat& f) { return f.name == "commonroad-xml"; }), names.end());
  // JSON is not claimed by the CommonRoad probe, nor CommonRoad by the JSON one.
  EXPECT_EQ(load_scenario(write_file(dir / "womd.xml", testing::small_womd_scene(11).dump())).num_steps, 11);
}

TEST(CommonRoadRegistry, FileErrorsNameTheFile) {
  const fs::path dir = testing::temp_dir();
  const std::string gz = testing::gzip_compress(commonroad_test_doc());
  const fs::path truncated = write_file(dir / "cut.xml.gz", gz.substr(0, gz.size() / 2));
  EXPECT_HAS(error_of([&] { load_scenario(truncated); }), truncated.string());
  const fs::path file = write_file(dir / "one.xml", commonroad_test_doc());
  EXPECT_HAS(error_of([&] { load_scenarios(file.string() + ":1"); }), "takes no selector");
  const fs::path other = write_file(dir / "other.xml", "<?xml version=\"1.0\"?><osm/>");
  EXPECT_HAS(error_of([&] { load_scenario(other); }), "not a known scene format");
}

TEST(CommonRoadRegistry, FoldersMixFormatsInPathOrder) {
  const fs::path dir = testing::temp_dir() / "mixed";
  fs::create_directories(dir / "sub");
  write_file(dir / "a_womd.json.gz", testing::gzip_compress(testing::small_womd_scene(91).dump()));
  write_file(dir / "b_cr.xml", commonroad_test_doc(20));
  write_file(dir / "sub" / "c_cr.xml.gz", testing::gzip_compress(commonroad_test_doc(40)));
  write_file(dir / "README.md", "# not a scene\n");
  write_file(dir / ".hidden.xml", commonroad_test_doc());
  const auto sources = scene_sources(dir);
  ASSERT_EQ(sources.size(), 3u);
  EXPECT_EQ(sources[0], dir / "a_womd.json.gz");
  EXPECT_EQ(sources[1], dir / "b_cr.xml");
  EXPECT_EQ(sources[2], dir / "sub" / "c_cr.xml.gz");
  const auto scenes = load_scenarios(dir.string());
  ASSERT_EQ(scenes.size(), 3u);
  EXPECT_EQ(scenes[0].num_steps, 91);
  EXPECT_EQ(scenes[1].num_steps, 20);
  EXPECT_EQ(scenes[2].num_steps, 40);
  LoadOptions two;
  two.max_scenes = 2;
  EXPECT_EQ(load_scenarios(dir.string(), two).size(), 2u);
  // A broken scene in a folder stops the load with its own name.
  const fs::path bad = write_file(dir / "sub" / "d_bad.xml", testing::edit_in(commonroad_test_doc(), "<dynamicObstacle id=\"100\">", "<type>car</type>", ""));
  const std::string e = error_of([&] { load_scenarios(dir.string()); });
  EXPECT_HAS(e, bad.string());
  EXPECT_HAS(e, "dynamicObstacle 100");
}

TEST(CommonRoadRegistry, AFolderWithoutScenesIsAnError) {
  const fs::path dir = testing::temp_dir() / "empty";
  fs::create_directories(dir);
  write_file(dir / "notes.txt", "nothing here\n");
  EXPECT_HAS(error_of([&] { load_scenarios(dir.string()); }), "a folder without scene files");
}

}  // namespace
}  // namespace imapsim
