// CommonRoad scene loading over the NGSIM scenes of $IMAPSIM_DATA/commonroad/ngsim, per
// location (US101, Lankershim, Peachtree):
//   BM_CommonRoadLoadGzip/<location>  load_scenario on each .xml.gz: read + gunzip + parse +
//                                     map and tracks (what `imapsim validate` does per file)
//   BM_CommonRoadParse/<location>     parse_commonroad_xml on text gunzipped once in setup
//   BM_WomdLoadGzipVal                the WOMD JSON loader on $IMAPSIM_DATA/womd/val, the same
//                                     counters, as the baseline measured in the same run
// bytes_per_second counts the decompressed text (XML here, JSON for WOMD, as imapsim_bench_load
// does); gz_bytes_per_second the compressed file bytes (the NGSIM XML compresses about 18:1);
// states/s the valid agent-steps produced, which compares formats of different verbosity (a
// CommonRoad state takes about 330 bytes of XML).
//   imapsim_bench_commonroad --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "bench/bench_data.h"
#include "env/io/commonroad/commonroad_xml.h"
#include "env/io/scenario_loader.h"

namespace {

namespace fs = std::filesystem;

struct SceneFile {
  fs::path path;
  std::size_t gz_bytes = 0;
  std::string text;  // decompressed
  std::int64_t states = 0;
};

std::vector<SceneFile> scene_files(const fs::path& dir, std::string_view suffix) {
  std::vector<SceneFile> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().string().ends_with(suffix)) {
      std::int64_t states = 0;
      for (const auto& t : imapsim::load_scenario(e.path()).tracks) states += std::count(t.valid.begin(), t.valid.end(), 1);
      files.push_back({e.path(), static_cast<std::size_t>(e.file_size()), imapsim::read_scenario_text(e.path()), states});
    }
  std::sort(files.begin(), files.end(), [](const SceneFile& a, const SceneFile& b) { return a.path < b.path; });
  return files;
}

void report(benchmark::State& state, const std::vector<SceneFile>& files) {
  std::size_t text = 0, gz = 0;
  std::int64_t states = 0;
  for (const auto& f : files) text += f.text.size(), gz += f.gz_bytes, states += f.states;
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text));
  state.counters["states/s"] = benchmark::Counter(static_cast<double>(state.iterations() * states), benchmark::Counter::kIsRate);
  state.counters["gz_bytes_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations() * gz), benchmark::Counter::kIsRate, benchmark::Counter::kIs1024);
  state.counters["scenes/s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * files.size()), benchmark::Counter::kIsRate);
}

void load_gzip(benchmark::State& state, const std::vector<SceneFile>& files) {
  for (auto _ : state)
    for (const auto& f : files) {
      imapsim::Scenario s = imapsim::load_scenario(f.path);
      benchmark::DoNotOptimize(s);
    }
  report(state, files);
}

void parse(benchmark::State& state, const std::vector<SceneFile>& files) {
  for (auto _ : state)
    for (const auto& f : files) {
      imapsim::Scenario s = imapsim::parse_commonroad_xml(f.text, f.path.string());
      benchmark::DoNotOptimize(s);
    }
  report(state, files);
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path root = imapsim::bench::data_dir() / "commonroad" / "ngsim";
  static std::vector<std::pair<std::string, std::vector<SceneFile>>> locations;
  for (const char* name : {"US101", "Lankershim", "Peachtree"})
    if (fs::is_directory(root / name)) locations.emplace_back(name, scene_files(root / name, ".xml.gz"));
  if (locations.empty()) {
    std::cerr << "imapsim_bench_commonroad: no scenes under " << root << " (set IMAPSIM_DATA)\n";
    return 1;
  }
  for (const auto& [name, files] : locations) {
    benchmark::RegisterBenchmark(("BM_CommonRoadLoadGzip/" + name).c_str(), load_gzip, files)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_CommonRoadParse/" + name).c_str(), parse, files)->Unit(benchmark::kMillisecond);
  }
  static std::vector<SceneFile> womd;
  if (const fs::path val = imapsim::bench::data_dir() / "womd" / "val"; fs::is_directory(val)) {
    womd = scene_files(val, ".json.gz");
    benchmark::RegisterBenchmark("BM_WomdLoadGzipVal", load_gzip, womd)->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
