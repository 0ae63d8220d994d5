// Engine throughput on real WOMD scenes with about 6, 36 and 100 simulated vehicles:
//   core:  the pure step (unicycle for every vehicle + FCL collisions and offroad), what planners
//          and batch tools call;
//   env:   Env::step, i.e. the same plus rewards, infos and every agent's vector observation
//          (16 nearest agents, up to 1000 road points within 80 m);
//   setup: compiling a SceneModel versus an Env on a shared one.
// Reported as agent-steps per second (items_per_second). Run: build/bench/imapsim_bench_env
// [--data FILE|DIR ...] [Google Benchmark flags]; without --data the scenes are the shared data
// set's womd/train and womd/val, and each case takes the scene whose vehicle count is nearest its
// argument.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "bench/bench_data.h"
#include "env/collision/collision_checker.h"
#include "env/core/error.h"
#include "env/env.h"
#include "env/io/scenario_loader.h"
#include "env/observation.h"
#include "env/scene_model.h"
#include "env/step.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;

int vehicles_at(const Scenario& s, int step) {
  int n = 0;
  for (const auto& t : s.tracks) n += t.type == AgentType::kVehicle && t.valid_at(step);
  return n;
}

// Where the scenes come from: --data FILE|DIR (any scene file the loader reads, or a folder of
// them), else the shared data set's womd/train and womd/val.
std::vector<fs::path>& data_sources() {
  static std::vector<fs::path> sources;
  return sources;
}

std::vector<fs::path> scene_files() {
  std::vector<fs::path> files;
  std::vector<fs::path> sources = data_sources();
  if (sources.empty()) {
    const fs::path root = bench::data_dir() / "womd";
    sources = {root / "train", root / "val"};
  }
  for (const fs::path& source : sources) {
    if (fs::is_regular_file(source)) {
      files.push_back(source);
      continue;
    }
    if (!fs::is_directory(source)) {
      std::fprintf(stderr, "imapsim_bench_env: --data %s is neither a scene file nor a folder\n", source.c_str());
      std::exit(2);
    }
    std::vector<fs::path> inside;
    for (const auto& e : fs::directory_iterator(source))
      if (e.is_regular_file()) inside.push_back(e.path());
    std::sort(inside.begin(), inside.end());
    files.insert(files.end(), inside.begin(), inside.end());
  }
  return files;
}

// The scene whose vehicle count at step 10 is nearest `target` (counters report the real count).
const Scenario& scene_with_vehicles(int target) {
  static std::map<int, Scenario> cache;
  if (auto it = cache.find(target); it != cache.end()) return it->second;
  static std::vector<Scenario> all = [] {
    std::vector<Scenario> scenes;
    for (const auto& f : scene_files()) {
      try {
        Scenario s = load_scenario(f);
        if (s.num_steps >= 30) scenes.push_back(std::move(s));  // room for a reset at step 10
      } catch (const Error& e) {
        std::fprintf(stderr, "imapsim_bench_env: skipping %s: %s\n", f.c_str(), e.what());
      }
    }
    if (scenes.empty()) {
      std::fprintf(stderr, "imapsim_bench_env: no scene of at least 30 steps found\n");
      std::exit(2);
    }
    return scenes;
  }();
  const Scenario* best = nullptr;
  for (const auto& s : all)
    if (!best || std::abs(vehicles_at(s, 10) - target) < std::abs(vehicles_at(*best, 10) - target)) best = &s;
  return cache.emplace(target, *best).first->second;
}

EnvConfig all_vehicles_simulated(const Scenario& s) {
  EnvConfig c;
  c.name = s.name;
  c.agents.ego.name = "bench";
  c.agents.others.name = "bench";
  c.agents.others_radius_m = 1e9;
  c.termination.on_collision = false;  // keep the agent count constant
  c.episode_steps = std::min(80, s.num_steps - 11);
  return c;
}

void core_step(benchmark::State& state, const Scenario& s) {
  const int n = static_cast<int>(s.tracks.size());
  std::vector<std::uint8_t> replayed(n, 1);
  int simulated = 0;
  for (int i = 0; i < n; ++i)
    if (s.tracks[i].type == AgentType::kVehicle && s.tracks[i].valid_at(10)) replayed[i] = 0, ++simulated;
  CollisionChecker checker(s.road_graph);
  const DynamicsConfig dynamics;
  std::vector<Action> actions(n, Action{0.5, 0.05});
  EnvState a = log_state(s, 10), b;
  std::vector<OrientedBox> boxes;
  for (auto _ : state) {
    if (a.step >= s.num_steps - 2) a = log_state(s, 10);  // keep replayed agents inside their logs
    advance(s, replayed, a, actions, dynamics, b);
    detect_collisions(s, checker, b, boxes);
    std::swap(a, b);
    benchmark::DoNotOptimize(a.collision_pairs.data());
  }
  state.SetItemsProcessed(state.iterations() * simulated);
  state.counters["vehicles"] = simulated;
  state.counters["tracks"] = n;
}

// Env::step with every simulated agent's observation. Arg 1 says which overload: 0 returns a new
// StepResult each step (allocating and zeroing every observation), 1 writes into one reused
// StepResult (what a training loop or the Python VectorEnv does).
void BM_CoreStep(benchmark::State& state) { core_step(state, scene_with_vehicles(static_cast<int>(state.range(0)))); }

// Scaling past the largest real scene: the 36-vehicle scene laid out `copies` times side by side,
// 2 km apart (copies never meet, so the work per vehicle should stay flat if nothing is O(n^2)).
Scenario tiled(const Scenario& s, int copies) {
  Scenario out = s;
  std::vector<Polyline> lines(s.road_graph.polylines().begin(), s.road_graph.polylines().end());
  for (int k = 1; k < copies; ++k) {
    const Vec2 shift{2000.0 * k, 0.0};
    for (Track t : s.tracks) {
      t.id += 1000000 * k;
      for (Vec2& p : t.position_m) p = p + shift;
      out.tracks.push_back(std::move(t));
    }
    for (const Polyline& line : s.road_graph.polylines()) {
      Polyline moved = line;
      for (Vec2& p : moved.points_m) p = p + shift;
      lines.push_back(std::move(moved));
    }
  }
  out.road_graph = RoadGraph(std::move(lines));
  return out;
}

void BM_CoreStepTiled(benchmark::State& state) {
  const Scenario s = tiled(scene_with_vehicles(36), static_cast<int>(state.range(0)));
  core_step(state, s);
}

void BM_EnvStepWithObservations(benchmark::State& state) {
  const Scenario& s = scene_with_vehicles(static_cast<int>(state.range(0)));
  const bool reuse = state.range(1) != 0;
  Env env(all_vehicles_simulated(s), s);
  AgentMap<Action> actions;
  StepResult result;
  std::int64_t agent_steps = 0;
  env.reset(0);
  for (auto _ : state) {
    if (env.done()) {
      state.PauseTiming();
      env.reset(0);
      state.ResumeTiming();
    }
    actions.clear();
    for (AgentId id : env.agents()) actions[id] = Action{0.5, 0.05};
    agent_steps += static_cast<std::int64_t>(actions.size());
    if (reuse) {
      env.step(actions, result);
      benchmark::DoNotOptimize(result.observations.size());
    } else {
      benchmark::DoNotOptimize(env.step(actions));
    }
  }
  state.SetItemsProcessed(agent_steps);
  state.counters["vehicles"] = static_cast<double>(env.possible_agents().size());
}

// One agent's observation alone (ObservationBuilder::build over every simulated agent of the
// reset state), with arg 1 road points (80 m), to split the observation's cost between the
// nearest-agent part and the road part; arg 2 picks the road loops' kernels (0: portable, 1: AVX2,
// 2: AVX-512, see env/observation_kernels.h; all give the same observations).
void BM_ObservationBuild(benchmark::State& state) {
  const Scenario& s = scene_with_vehicles(static_cast<int>(state.range(0)));
  EnvConfig config = all_vehicles_simulated(s);
  config.observation.max_road_points = static_cast<int>(state.range(1));
  Env env(config, s);
  env.reset(0);
  ObservationBuilder observer(env.model()->scenario(), config.observation);
  const auto isa = static_cast<observation_kernels::Isa>(state.range(2));
  if (!observation_kernels::cpu_runs(isa)) {
    state.SkipWithError("this CPU does not run these kernels");
    return;
  }
  observer.set_kernels(isa);
  state.SetLabel(observation_kernels::isa_name(observer.kernels()));
  std::vector<int> agents;
  for (AgentId id : env.agents()) agents.push_back(env.track_index(id));
  // One buffer per agent, as Env::step writes them.
  std::vector<std::vector<float>> out(agents.size(), std::vector<float>(observer.config().size()));
  ObservationScratch scratch;
  for (auto _ : state)
    for (std::size_t k = 0; k < agents.size(); ++k) {
      observer.build(env.state(), agents[k], {}, out[k], scratch);
      benchmark::DoNotOptimize(out[k].data());
    }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(agents.size()));
}

// The machine's own limit for the step with observations: only writing every simulated agent's
// observation buffer (as many floats as ObservationBuilder::build writes, one buffer per agent as
// Env::step keeps them), with nothing computed. At the default sizes an observation is 48 KB, so
// a 36-vehicle step writes 1.7 MB: more than this machine's 2 MB L2 holds with anything else.
void BM_ObservationWriteFloor(benchmark::State& state) {
  const Scenario& s = scene_with_vehicles(static_cast<int>(state.range(0)));
  const EnvConfig config = all_vehicles_simulated(s);
  Env env(config, s);
  env.reset(0);
  const std::size_t agents = env.agents().size();
  std::vector<std::vector<float>> out(agents, std::vector<float>(config.observation.size()));
  float value = 0.0f;
  for (auto _ : state) {
    value += 1.0f;
    for (auto& o : out) {
      std::fill(o.begin(), o.end(), value);
      benchmark::DoNotOptimize(o.data());
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(agents));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(agents * out[0].size() * sizeof(float)));
}

// What a new environment costs: compiling the scene (re-centring, FCL road edges, road index,
// logged paths) versus an Env on an already compiled, shared SceneModel (its workspace only).
void BM_CompileSceneModel(benchmark::State& state) {
  const Scenario& s = scene_with_vehicles(static_cast<int>(state.range(0)));
  const EnvConfig config = all_vehicles_simulated(s);
  for (auto _ : state) benchmark::DoNotOptimize(SceneModel::compile(config, s));
}

void BM_EnvOnSharedModel(benchmark::State& state) {
  const Scenario& s = scene_with_vehicles(static_cast<int>(state.range(0)));
  const auto model = SceneModel::compile(all_vehicles_simulated(s), s);
  for (auto _ : state) {
    Env env(model);
    benchmark::DoNotOptimize(env.possible_agents().data());
  }
}

BENCHMARK(BM_CoreStep)->Arg(6)->Arg(20)->Arg(36)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ObservationBuild)
    ->ArgsProduct({{36}, {0, 1000}, {0, 1, 2}})
    ->ArgNames({"vehicles", "road_points", "kernels"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ObservationWriteFloor)->Arg(36)->ArgName("vehicles")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CoreStepTiled)->Arg(1)->Arg(2)->Arg(4)->Arg(6)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CompileSceneModel)->Arg(36)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EnvOnSharedModel)->Arg(36)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EnvStepWithObservations)
    ->ArgsProduct({{6, 36, 100}, {0, 1}})
    ->ArgNames({"vehicles", "reuse"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace imapsim

// Google Benchmark's main plus --data FILE|DIR (repeatable), taken out before it parses.
int main(int argc, char** argv) {
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--data" && i + 1 < argc) {
      imapsim::data_sources().emplace_back(argv[++i]);
    } else if (arg.rfind("--data=", 0) == 0) {
      imapsim::data_sources().emplace_back(arg.substr(7));
    } else {
      rest.push_back(argv[i]);
    }
  }
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
