// The scenario loader's registry routes l5kit zarr directories (and DIR:SCENE) to the reader.
#include <gtest/gtest.h>

#include "env/io/lyft_zarr/lyft_zarr.h"
#include "env/io/scenario_loader.h"
#include "env/io/scenario_summary.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

TEST(LyftZarrRegistry, ScenarioLoaderAcceptsZarrDirectories) {
  const std::string path = (testing::shared_data_dir() / "lyft" / "single_scene.zarr").string();
  const auto all = load_scenarios(path);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].num_steps, 248);
  EXPECT_TRUE(all[0].road_graph.empty());
  const Scenario one = load_scenario(path + ":0");
  EXPECT_EQ(one.tracks.size(), all[0].tracks.size());
  // The summary `imapsim validate` prints copes with a scene without a map.
  EXPECT_FALSE(summarize_scenario(one).empty());
}

}  // namespace
}  // namespace imapsim
