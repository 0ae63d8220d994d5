// CommonRoad scenes downstream of the reader: the Env replays their logs exactly, and a
// rendered frame of a US-101 scene shows its lanes where the map puts them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "env/draw/scene_drawing.h"
#include "env/env.h"
#include "env/io/scenario_loader.h"
#include "render/osmesa_renderer.h"
#include "render/png_io.h"
#include "render/style.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> ngsim_files(const char* location) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(testing::shared_data_dir() / "commonroad" / "ngsim" / location))
    if (e.path().string().ends_with(".xml.gz")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(CommonRoadScene, LogReplayHasZeroDisplacementError) {
  int episodes = 0;
  for (const char* location : {"US101", "Lankershim", "Peachtree"}) {
    const auto files = ngsim_files(location);
    ASSERT_FALSE(files.empty()) << location;
    for (std::size_t i = 0; i < files.size(); i += 4) {  // a quarter of each location
      SCOPED_TRACE(files[i].string());
      EnvConfig config = EnvConfig::for_data_file(files[i].string());
      // An episode needs a step after its start (the 1.0 s Lankershim scenes have none, as
      // WOMD's 11-step test-split files).
      if (load_scenario(files[i]).num_steps <= config.start_step + 1) continue;
      config.episode_steps = 1000;          // to the end of the log, whatever its length
      config.agents.others_radius_m = 1e9;  // evaluate every vehicle
      Env env(load_scene_model(config));
      env.reset(0);
      while (!env.done()) env.step({});
      const EpisodeMetrics m = env.metrics();
      EXPECT_EQ(m.steps, env.scenario().num_steps - 1 - config.start_step);
      EXPECT_EQ(m.ade_ego, 0.0);
      EXPECT_EQ(m.fde_ego, 0.0);
      ASSERT_GT(m.others, 0);
      EXPECT_EQ(m.ade_others, 0.0);
      EXPECT_EQ(m.fde_others, 0.0);
      ++episodes;
    }
  }
  EXPECT_GT(episodes, 20);
}

RenderOptions frame_options() {
  RenderOptions o;
  o.width = o.height = 512;
  o.view_radius_m = 50.0;
  o.show_time = false;
  o.show_scale_bar = false;
  return o;
}

bool near_colour(std::uint32_t p, Rgb want, int tolerance) {
  return std::abs(static_cast<int>((p >> 16) & 255) - want.r) <= tolerance &&
         std::abs(static_cast<int>((p >> 8) & 255) - want.g) <= tolerance &&
         std::abs(static_cast<int>(p & 255) - want.b) <= tolerance;
}

// The fraction of the map's `type` vertices inside the frame whose pixel (or a neighbour) has
// that road type's colour.
double drawn_fraction(const Scenario& s, const SceneDrawing& scene, const RgbImage& img, RoadType type) {
  const ViewTransform view = view_for(scene, frame_options());
  const Rgb colour = road_style(type).colour;
  int inside = 0, drawn = 0;
  for (int i : s.road_graph.of_type(type))
    for (const Vec2& p : s.road_graph.polylines()[i].points_m) {
      const Vec2 px = view.to_pixel(p);
      const int col = static_cast<int>(std::floor(px.x)), row = static_cast<int>(std::floor(px.y));
      if (row < 2 || col < 2 || row >= img.height - 2 || col >= img.width - 2) continue;
      ++inside;
      bool hit = false;
      for (int dr = -1; dr <= 1 && !hit; ++dr)
        for (int dc = -1; dc <= 1 && !hit; ++dc) hit = near_colour(img.pixel(row + dr, col + dc), colour, 30);
      drawn += hit;
    }
  EXPECT_GT(inside, 100) << to_string(type) << " vertices in the frame";
  return inside ? static_cast<double>(drawn) / inside : 0.0;
}

TEST(CommonRoadScene, RenderedUs101FrameShowsTheLanes) {
  const fs::path file = ngsim_files("US101").front();
  const Scenario s = load_scenario(file);
  const SceneDrawing scene = describe_log_step(s, s.current_step);
  ASSERT_FALSE(scene.roads.empty());
  const fs::path png = testing::temp_dir() / "us101.png";
  write_png(png, OsmesaRenderer(frame_options()).render(scene));
  const RgbImage img = read_png(png);
  ASSERT_EQ(img.width, 512);
  // Without the map, the same vertices fall on background or vehicles: the control.
  SceneDrawing bare = scene;
  bare.roads.clear();
  const RgbImage control = OsmesaRenderer(frame_options()).render(bare);
  for (RoadType type : {RoadType::kRoadEdge, RoadType::kRoadLine}) {
    const double with_map = drawn_fraction(s, scene, img, type);
    const double without = drawn_fraction(s, scene, control, type);
    EXPECT_GT(with_map, 0.8) << to_string(type);
    EXPECT_LT(without, 0.1) << to_string(type);
    std::cout << to_string(type) << ": " << with_map << " of the vertices drawn (" << without << " without the map)\n";
  }
}

}  // namespace
}  // namespace imapsim
