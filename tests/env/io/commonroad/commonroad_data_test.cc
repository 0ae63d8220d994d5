// The CommonRoad reader on the real NGSIM scenes of the shared data (commonroad/ngsim):
// counts against an independent scan of the XML text, the recorded speeds against finite
// differences of the positions, and the lane links against the geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "env/io/scenario_loader.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;

fs::path ngsim_dir() { return testing::shared_data_dir() / "commonroad" / "ngsim"; }

std::vector<fs::path> ngsim_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(ngsim_dir()))
    if (e.is_regular_file() && e.path().string().ends_with(".xml.gz")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// The scene length by plain text search, independent of the reader: 1 + the largest integer
// in a "<time>" whose first child is "<exact>" (the obstacles' states; the planning problem's
// initial state at step 0 cannot raise it).
int scanned_steps(const std::string& text) {
  long last = -1;
  const std::string open = "<time>";
  for (auto at = text.find(open); at != std::string::npos; at = text.find(open, at + 1)) {
    const auto exact = text.find_first_not_of(" \t\r\n", at + open.size());
    if (text.compare(exact, 7, "<exact>") != 0) continue;
    last = std::max(last, std::stol(text.substr(exact + 7, 12)));
  }
  return static_cast<int>(last + 1);
}

TEST(CommonRoadData, EveryNgsimSceneMatchesAnIndependentCount) {
  const auto files = ngsim_files();
  ASSERT_FALSE(files.empty()) << "no .xml.gz under " << ngsim_dir();
  long lanelets = 0, tracks = 0, steps = 0;
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const std::string text = read_scenario_text(file);
    const Scenario s = load_scenario(file);
    ASSERT_EQ(s.road_graph.of_type(RoadType::kLane).size(), occurrences(text, "<lanelet id="));
    ASSERT_EQ(s.tracks.size(), occurrences(text, "<dynamicObstacle id=") + occurrences(text, "<staticObstacle id="));
    ASSERT_EQ(s.num_steps, scanned_steps(text));
    EXPECT_FALSE(s.road_graph.of_type(RoadType::kRoadEdge).empty());
    EXPECT_EQ(s.name + ".xml.gz", file.filename().string());  // the files are named by benchmarkID
    ASSERT_GE(s.ego_index, 0);
    EXPECT_EQ(s.ego_rule, EgoRule::kNearestToCentroid);
    EXPECT_TRUE(s.ego().valid_at(s.current_step));
    lanelets += static_cast<long>(s.road_graph.of_type(RoadType::kLane).size());
    tracks += static_cast<long>(s.tracks.size());
    steps += s.num_steps;
  }
  RecordProperty("scenes", static_cast<int>(files.size()));
  RecordProperty("lanelets", static_cast<int>(lanelets));
  RecordProperty("tracks", static_cast<int>(tracks));
  RecordProperty("steps", static_cast<int>(steps));
  std::cout << files.size() << " scenes, " << lanelets << " lanelets, " << tracks << " tracks, " << steps << " steps\n";
}

TEST(CommonRoadData, TheFolderLoadsAsOneSourceWithEveryScene) {
  const auto files = ngsim_files();
  const auto scenes = load_scenarios(ngsim_dir().string());
  ASSERT_EQ(scenes.size(), files.size());
  for (std::size_t i = 0; i < files.size(); ++i) EXPECT_EQ(scenes[i].source, files[i].string());
  LoadOptions first_five;
  first_five.max_scenes = 5;
  EXPECT_EQ(load_scenarios(ngsim_dir().string(), first_five).size(), 5u);
}

// NGSIM's stored speeds and the positions agree: median ratio 1, nearly all within 10 %; the
// heading points along the motion.
TEST(CommonRoadData, FiniteDifferenceSpeedMatchesTheStoredVelocity) {
  std::vector<double> ratios, heading_errors;
  for (const fs::path& file : ngsim_files()) {
    const Scenario s = load_scenario(file);
    for (const Track& t : s.tracks)
      for (int k = 1; k + 1 < s.num_steps; ++k) {
        if (!t.valid_at(k - 1) || !t.valid_at(k + 1)) continue;
        const double stored = t.velocity_mps[k].norm();
        if (stored < 1.0) continue;
        const Vec2 d = t.position_m[k + 1] - t.position_m[k - 1];
        ratios.push_back(d.norm() / (2 * s.dt_s) / stored);
        const double along = std::atan2(t.velocity_mps[k].y, t.velocity_mps[k].x);
        heading_errors.push_back(std::abs(std::remainder(std::atan2(d.y, d.x) - along, 2 * 3.14159265358979323846)));
      }
  }
  ASSERT_GT(ratios.size(), 10000u);
  std::sort(ratios.begin(), ratios.end());
  std::sort(heading_errors.begin(), heading_errors.end());
  const double median = ratios[ratios.size() / 2];
  const double within = static_cast<double>(std::count_if(ratios.begin(), ratios.end(), [](double r) { return std::abs(r - 1) < 0.1; })) /
                        static_cast<double>(ratios.size());
  EXPECT_NEAR(median, 1.0, 0.02);
  EXPECT_GT(within, 0.95);
  EXPECT_LT(heading_errors[heading_errors.size() / 2], 0.02);
  std::cout << ratios.size() << " samples: median speed ratio " << median << ", within 10 %: " << within
            << ", median heading error " << heading_errors[heading_errors.size() / 2] << " rad\n";
}

// A lane's successor starts where it ends (CommonRoad's lanelet links are geometric too).
TEST(CommonRoadData, LaneLinksJoinEndToStart) {
  int links = 0, joined = 0;
  for (const fs::path& file : ngsim_files()) {
    const Scenario s = load_scenario(file);
    const auto lanes = s.road_graph.of_type(RoadType::kLane);
    auto lane = [&](std::int64_t id) -> const Polyline* {
      for (int i : lanes)
        if (s.road_graph.polylines()[i].id == id) return &s.road_graph.polylines()[i];
      return nullptr;
    };
    for (int i : lanes) {
      const Polyline& p = s.road_graph.polylines()[i];
      for (const auto id : p.successor_ids) {
        const Polyline* next = lane(id);
        ASSERT_NE(next, nullptr) << file << ": lane " << p.id << " -> " << id;
        EXPECT_NE(std::find(next->predecessor_ids.begin(), next->predecessor_ids.end(), p.id), next->predecessor_ids.end());
        ++links;
        joined += (next->points_m.front() - p.points_m.back()).norm() < 0.5;
      }
    }
  }
  ASSERT_GT(links, 1000);
  EXPECT_GT(joined, links * 95 / 100);
  std::cout << links << " successor links, " << joined << " join within 0.5 m\n";
}

bool crosses(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  auto side = [](Vec2 p, Vec2 q, Vec2 r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
  return side(a, b, c) * side(a, b, d) < 0 && side(c, d, a) * side(c, d, b) < 0;
}

// The recorded vehicles drive on the road: few of their paths cross a road edge (the edges
// inside junctions, where turning lanes overlap, are not emitted; lane changes cross lines,
// not edges).
TEST(CommonRoadData, RecordedPathsRarelyCrossRoadEdges) {
  for (const char* location : {"US101", "Lankershim", "Peachtree"}) {
    int paths = 0, crossing = 0;
    for (const fs::path& file : ngsim_files()) {
      if (file.parent_path().filename() != location) continue;
      const Scenario s = load_scenario(file);
      for (const Track& t : s.tracks) {
        bool crossed = false;
        for (int k = 1; k < s.num_steps && !crossed; ++k) {
          if (!t.valid_at(k - 1) || !t.valid_at(k)) continue;
          for (int e : s.road_graph.of_type(RoadType::kRoadEdge)) {
            const auto& pts = s.road_graph.polylines()[e].points_m;
            for (std::size_t i = 1; i < pts.size() && !crossed; ++i)
              crossed = crosses(t.position_m[k - 1], t.position_m[k], pts[i - 1], pts[i]);
          }
        }
        ++paths;
        crossing += crossed;
      }
    }
    ASSERT_GT(paths, 100) << location;
    EXPECT_LT(crossing, paths / 10) << location;
    std::cout << location << ": " << crossing << " of " << paths << " recorded paths cross a road edge\n";
  }
}

}  // namespace
}  // namespace imapsim
