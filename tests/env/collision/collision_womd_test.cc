// CollisionChecker on real WOMD scenes against the brute-force reference: every agent pair and
// every agent x road-edge segment pair checked with the separating-axis test.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "env/collision/collision_checker.h"
#include "env/io/scenario_loader.h"
#include "tests/env/collision/reference_geometry.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;
constexpr double kAmbiguousM = 1e-5;  // pairs this close to touching may go either way

std::vector<fs::path> scene_files(int count) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(testing::shared_data_dir() / "womd" / "val"))
    files.push_back(e.path());
  std::sort(files.begin(), files.end());
  files.resize(std::min<std::size_t>(files.size(), static_cast<std::size_t>(count)));
  return files;
}

// Road-edge segments as the checker models them: 1 mm rectangles.
std::vector<OrientedBox> edge_rectangles(const RoadGraph& roads) {
  std::vector<OrientedBox> out;
  for (int index : roads.of_type(RoadType::kRoadEdge)) {
    const auto& p = roads.polylines()[index].points_m;
    for (std::size_t k = 0; k + 1 < p.size(); ++k) {
      const Vec2 d = p[k + 1] - p[k];
      const double length = d.norm();
      if (!(length > 1e-9)) continue;
      OrientedBox b;
      b.center_m = 0.5 * (p[k] + p[k + 1]);
      b.cos_heading = d.x / length;
      b.sin_heading = d.y / length;
      b.length_m = length;
      b.width_m = kRoadEdgeThicknessM;
      out.push_back(b);
    }
  }
  return out;
}

TEST(CollisionWomd, PairsAndOffroadMatchBruteForce) {
  int scenes = 0, agent_steps = 0, pairs_seen = 0, offroad_seen = 0;
  for (const auto& file : scene_files(8)) {
    Scenario s = load_scenario(file);
    transform_scenario(s, ego_frame(s, s.current_step));
    const auto edges = edge_rectangles(s.road_graph);
    CollisionChecker checker(s.road_graph);
    ASSERT_EQ(checker.num_road_edge_segments(), static_cast<int>(edges.size()));
    const int n = static_cast<int>(s.tracks.size());
    for (int t = s.current_step; t < s.num_steps; t += 10) {
      std::vector<OrientedBox> boxes(n);
      std::vector<std::uint8_t> present(n, 0);
      for (int i = 0; i < n; ++i) {
        const Track& track = s.tracks[i];
        if (!track.valid_at(t)) continue;  // invalid samples never enter the checker
        present[i] = 1;
        boxes[i] = testing::make_box(track.position_m[t].x, track.position_m[t].y, track.heading_rad[t],
                                     track.length_m, track.width_m);
        ++agent_steps;
      }
      checker.update(boxes, present);
      const auto pairs = checker.overlapping_pairs();
      std::vector<std::uint8_t> offroad(n);
      checker.offroad(offroad);
      for (int i = 0; i < n; ++i) {
        if (!present[i]) {
          EXPECT_EQ(offroad[i], 0);
          continue;
        }
        for (int j = i + 1; j < n; ++j) {
          if (!present[j]) continue;
          const double sep = testing::sat_separation(boxes[i], boxes[j]);
          if (std::abs(sep) < kAmbiguousM) continue;
          const bool found = std::binary_search(pairs.begin(), pairs.end(), std::make_pair(i, j));
          EXPECT_EQ(found, sep < 0) << file.filename() << " step " << t << " pair " << i << "," << j;
          pairs_seen += found;
        }
        bool crossing = false, ambiguous = false;
        for (const auto& e : edges) {
          const double sep = testing::sat_separation(boxes[i], e);
          ambiguous |= std::abs(sep) < kAmbiguousM;
          crossing |= sep < -kAmbiguousM;
        }
        if (!crossing && ambiguous) continue;
        EXPECT_EQ(offroad[i], crossing ? 1 : 0) << file.filename() << " step " << t << " agent " << i;
        offroad_seen += crossing;
      }
    }
    ++scenes;
  }
  EXPECT_EQ(scenes, 8);
  EXPECT_GT(agent_steps, 1000);
  EXPECT_GT(offroad_seen, 0);  // real logs have agents across road edges (parking, driveways)
  RecordProperty("overlapping_pairs", pairs_seen);
  RecordProperty("offroad_agent_steps", offroad_seen);
  RecordProperty("agent_steps", agent_steps);
}

}  // namespace
}  // namespace imapsim
