// Collision checking throughput: CollisionChecker::update + overlapping_pairs + offroad per
// step, reported as agent-steps/s (items/s). Goal: >= 2 M agent-steps/s per core for the whole
// engine at 36 vehicles, i.e. roughly <= 15 us per step for these three calls.
//
// Cases:
// - Synthetic/N: N vehicles driving in the lanes of a road grid (blocks of 80 m, 4 lanes per
//   road, road edges sampled every 0.5 m like WOMD), moved every step.
// - RealScene/N: a WOMD training scene (the one with the most agents valid at the current step
//   among the first files of $IMAPSIM_DATA/womd/train, default <source>/../shared/data) in its ego
//   frame; the N agents nearest the ego are replayed from the log, one logged step per
//   iteration, with presence = validity.
//   parts=1/2/3 break the 36-agent case down: update only, update + pairs, update + offroad.
// - RangeSensorScan/R: one 360-degree scan of R rays (50 m) from the ego of the real scene,
//   100 agents present (scans per second). RangeSensorUpdate/N: moving N agents' boxes.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <vector>

#include "bench/bench_data.h"
#include "env/collision/collision_checker.h"
#include "env/io/scenario_loader.h"
#include "env/sensors/range_sensor.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

OrientedBox box_at(Vec2 c, double heading_rad, double length_m, double width_m) {
  OrientedBox b;
  b.center_m = c;
  b.cos_heading = std::cos(heading_rad);
  b.sin_heading = std::sin(heading_rad);
  b.length_m = length_m;
  b.width_m = width_m;
  return b;
}

// ---- Synthetic scene. ----

struct SyntheticScene {
  RoadGraph roads;
  std::vector<OrientedBox> boxes;
  std::vector<Vec2> velocity_mps;  // along the lane (the box heading has some jitter)
};

constexpr double kBlockM = 80.0;      // road spacing
constexpr double kHalfRoadM = 7.0;    // 4 lanes of 3.5 m
constexpr int kBlocks = 4;            // 4 x 4 grid: 320 m square

SyntheticScene make_synthetic(int n) {
  SyntheticScene s;
  std::vector<Polyline> lines;
  // Each road (along x at y = k * block, and along y) has two edges at +-kHalfRoadM, broken at
  // crossings; points every 0.5 m as in WOMD.
  for (int k = 0; k <= kBlocks; ++k) {
    const double c = k * kBlockM;
    for (int b = 0; b < kBlocks; ++b) {
      const double from = b * kBlockM + kHalfRoadM, to = (b + 1) * kBlockM - kHalfRoadM;
      for (double side : {-kHalfRoadM, kHalfRoadM})
        for (int axis = 0; axis < 2; ++axis) {
          Polyline p;
          p.type = RoadType::kRoadEdge;
          for (double t = from; t <= to + 1e-9; t += 0.5)
            p.points_m.push_back(axis == 0 ? Vec2{t, c + side} : Vec2{c + side, t});
          lines.push_back(std::move(p));
        }
    }
  }
  s.roads = RoadGraph(std::move(lines));
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<int> road(0, kBlocks), lane(0, 3);
  std::uniform_real_distribution<double> along(0, kBlocks * kBlockM), jitter(-0.3, 0.3),
      yaw_jitter(-0.05, 0.05), speed(3, 15), len(4.0, 5.5), wid(1.8, 2.2);
  for (int i = 0; i < n; ++i) {
    const double offset = -kHalfRoadM + 1.75 + 3.5 * lane(rng) + jitter(rng);
    const double c = road(rng) * kBlockM + offset, t = along(rng);
    const bool along_x = i % 2 == 0;
    const double lane_heading = (offset > 0 ? 0.0 : kPi) + (along_x ? 0.0 : kPi / 2);
    s.boxes.push_back(box_at(along_x ? Vec2{t, c} : Vec2{c, t}, lane_heading + yaw_jitter(rng), len(rng), wid(rng)));
    const double v = speed(rng);
    s.velocity_mps.push_back({v * std::cos(lane_heading), v * std::sin(lane_heading)});
  }
  return s;
}

void BM_CollisionSynthetic(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  SyntheticScene scene = make_synthetic(n);
  CollisionChecker checker(scene.roads);
  const std::vector<std::uint8_t> present(n, 1);
  std::vector<std::uint8_t> offroad(n);
  std::size_t pairs = 0, offroad_count = 0;
  const double span = kBlocks * kBlockM;
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) {  // drive 0.1 s along the heading, wrapping around the grid
      OrientedBox& b = scene.boxes[i];
      b.center_m.x = std::fmod(b.center_m.x + 0.1 * scene.velocity_mps[i].x + span, span);
      b.center_m.y = std::fmod(b.center_m.y + 0.1 * scene.velocity_mps[i].y + span, span);
    }
    checker.update(scene.boxes, present);
    const auto p = checker.overlapping_pairs();
    checker.offroad(offroad);
    pairs += p.size();
    offroad_count += static_cast<std::size_t>(std::count(offroad.begin(), offroad.end(), 1));
    benchmark::DoNotOptimize(p.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * n);
  state.counters["pairs/step"] = static_cast<double>(pairs) / static_cast<double>(state.iterations());
  state.counters["offroad/step"] = static_cast<double>(offroad_count) / static_cast<double>(state.iterations());
  state.counters["edge_segments"] = checker.num_road_edge_segments();
}
BENCHMARK(BM_CollisionSynthetic)->Arg(6)->Arg(36)->Arg(100);

// ---- Real scene. ----

using imapsim::bench::data_dir;

// Loads (once) the scene with the most agents valid at the current step among the first
// training files, re-centred on the ego at the current step. nullptr when there is no data.
const Scenario* real_scene() {
  static std::unique_ptr<Scenario> scene = [] {
    std::unique_ptr<Scenario> best;
    const fs::path dir = data_dir() / "womd" / "train";
    if (!fs::is_directory(dir)) return best;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    files.resize(std::min<std::size_t>(files.size(), 24));
    auto valid_count = [](const Scenario& s) {
      return std::count_if(s.tracks.begin(), s.tracks.end(),
                           [&](const Track& t) { return t.valid_at(s.current_step); });
    };
    for (const auto& f : files) {
      auto s = std::make_unique<Scenario>(load_scenario(f));
      if (!s->has_future()) continue;
      if (!best || valid_count(*s) > valid_count(*best)) best = std::move(s);
    }
    if (best) transform_scenario(*best, ego_frame(*best, best->current_step));
    return best;
  }();
  return scene.get();
}

// Boxes and presence of the chosen tracks at every step (zero-size boxes get 0.1 m so that
// they stay valid input; WOMD has a few).
struct Replay {
  std::vector<std::vector<OrientedBox>> boxes;
  std::vector<std::vector<std::uint8_t>> present;
  std::size_t agent_steps = 0;
};

Replay make_replay(const Scenario& s, int n) {
  std::vector<int> chosen;
  for (int i = 0; i < static_cast<int>(s.tracks.size()); ++i)
    if (s.tracks[i].valid_at(s.current_step)) chosen.push_back(i);
  const Vec2 ego = s.ego().position_m[s.current_step];
  std::sort(chosen.begin(), chosen.end(), [&](int a, int b) {
    return (s.tracks[a].position_m[s.current_step] - ego).norm() <
           (s.tracks[b].position_m[s.current_step] - ego).norm();
  });
  chosen.resize(std::min<std::size_t>(chosen.size(), static_cast<std::size_t>(n)));
  Replay r;
  for (int t = s.current_step; t < s.num_steps; ++t) {
    std::vector<OrientedBox> boxes(chosen.size());
    std::vector<std::uint8_t> present(chosen.size(), 0);
    for (std::size_t k = 0; k < chosen.size(); ++k) {
      const Track& track = s.tracks[chosen[k]];
      if (!track.valid_at(t)) continue;
      present[k] = 1;
      ++r.agent_steps;
      boxes[k] = box_at(track.position_m[t], track.heading_rad[t], std::max(track.length_m, 0.1),
                        std::max(track.width_m, 0.1));
    }
    r.boxes.push_back(std::move(boxes));
    r.present.push_back(std::move(present));
  }
  return r;
}

// Which calls a real-scene iteration makes (the breakdown cases).
enum Parts { kAll = 0, kUpdateOnly = 1, kUpdatePairs = 2, kUpdateOffroad = 3 };

void BM_CollisionRealScene(benchmark::State& state) {
  const Scenario* scene = real_scene();
  if (!scene) {
    state.SkipWithError("no WOMD data (set IMAPSIM_DATA)");
    return;
  }
  const Replay replay = make_replay(*scene, static_cast<int>(state.range(0)));
  const auto parts = static_cast<Parts>(state.range(1));
  CollisionChecker checker(scene->road_graph);
  const std::size_t n = replay.boxes.front().size();
  std::vector<std::uint8_t> offroad(n);
  std::size_t t = 0, items = 0, pairs = 0, offroad_count = 0;
  for (auto _ : state) {
    checker.update(replay.boxes[t], replay.present[t]);
    std::vector<std::pair<int, int>> p;
    if (parts == kAll || parts == kUpdatePairs) p = checker.overlapping_pairs();
    if (parts == kAll || parts == kUpdateOffroad) checker.offroad(offroad);
    pairs += p.size();
    offroad_count += static_cast<std::size_t>(std::count(offroad.begin(), offroad.end(), 1));
    items += static_cast<std::size_t>(std::count(replay.present[t].begin(), replay.present[t].end(), 1));
    benchmark::DoNotOptimize(p.data());
    t = (t + 1) % replay.boxes.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(items));
  state.counters["agents"] = static_cast<double>(n);

  state.counters["pairs/step"] = static_cast<double>(pairs) / static_cast<double>(state.iterations());
  state.counters["offroad/step"] = static_cast<double>(offroad_count) / static_cast<double>(state.iterations());
  state.counters["edge_segments"] = checker.num_road_edge_segments();
}
BENCHMARK(BM_CollisionRealScene)
    ->ArgNames({"agents", "parts"})
    ->Args({6, kAll})
    ->Args({36, kAll})
    ->Args({100, kAll})
    ->Args({36, kUpdateOnly})
    ->Args({36, kUpdatePairs})
    ->Args({36, kUpdateOffroad});

void BM_RangeSensorScan(benchmark::State& state) {
  const Scenario* scene = real_scene();
  if (!scene) {
    state.SkipWithError("no WOMD data (set IMAPSIM_DATA)");
    return;
  }
  const Replay replay = make_replay(*scene, 100);
  RangeSensorConfig config;
  config.num_rays = static_cast<int>(state.range(0));
  RangeSensor sensor(scene->road_graph, config);
  sensor.update(replay.boxes.front(), replay.present.front());
  std::vector<double> ranges(config.num_rays);
  const OrientedBox& self = replay.boxes.front().front();  // the ego (nearest to itself)
  for (auto _ : state) {
    sensor.scan(self.center_m, std::atan2(self.sin_heading, self.cos_heading), 0, ranges);
    benchmark::DoNotOptimize(ranges.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_RangeSensorScan)->Arg(32)->Arg(128);

// RangeSensor::update for the N agents nearest the ego, replayed from the log (agent-steps/s).
void BM_RangeSensorUpdate(benchmark::State& state) {
  const Scenario* scene = real_scene();
  if (!scene) {
    state.SkipWithError("no WOMD data (set IMAPSIM_DATA)");
    return;
  }
  const Replay replay = make_replay(*scene, static_cast<int>(state.range(0)));
  RangeSensor sensor(scene->road_graph, RangeSensorConfig{});
  std::size_t t = 0, items = 0;
  for (auto _ : state) {
    sensor.update(replay.boxes[t], replay.present[t]);
    items += static_cast<std::size_t>(std::count(replay.present[t].begin(), replay.present[t].end(), 1));
    t = (t + 1) % replay.boxes.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(items));
}
BENCHMARK(BM_RangeSensorUpdate)->Arg(36)->Arg(100);

}  // namespace
}  // namespace imapsim

BENCHMARK_MAIN();
