// Scene loading throughput in MB/s of JSON text (SetBytesProcessed counts the decompressed
// JSON in both cases, so the two numbers compare directly):
//   BM_ParseJson/<scene>   parse_womd_json on text decompressed once in setup
//   BM_LoadGzip/<scene>    load_scenario on the .json.gz file: read + gunzip + parse
//   BM_ParseJsonAllVal     parse every val scene (text held in memory)
// Real data: $IMAPSIM_DATA or <source>/../shared/data, and the shipped scenarios/womd scenes.
//   imapsim_bench_load --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "bench/bench_data.h"
#include "env/io/scenario_loader.h"

namespace {

namespace fs = std::filesystem;

using imapsim::bench::data_dir;
using imapsim::bench::source_dir;

std::vector<fs::path> gz_files(const fs::path& dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".gz") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

void parse_json(benchmark::State& state, const fs::path& file) {
  const std::string text = imapsim::read_scenario_text(file);
  for (auto _ : state) {
    imapsim::Scenario s = imapsim::parse_womd_json(text, file.string());
    benchmark::DoNotOptimize(s);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
  state.counters["json_MB"] = static_cast<double>(text.size()) / 1e6;
}

void load_gzip(benchmark::State& state, const fs::path& file) {
  const std::size_t json_bytes = imapsim::read_scenario_text(file).size();
  for (auto _ : state) {
    imapsim::Scenario s = imapsim::load_scenario(file);
    benchmark::DoNotOptimize(s);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * json_bytes));
}

void parse_all_val(benchmark::State& state) {
  std::vector<std::pair<fs::path, std::string>> texts;
  std::size_t bytes = 0;
  for (const auto& f : gz_files(data_dir() / "womd" / "val")) {
    texts.emplace_back(f, imapsim::read_scenario_text(f));
    bytes += texts.back().second.size();
  }
  for (auto _ : state)
    for (const auto& [f, text] : texts) {
      imapsim::Scenario s = imapsim::parse_womd_json(text, f.string());
      benchmark::DoNotOptimize(s);
    }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
  state.counters["scenes"] = static_cast<double>(texts.size());
}

}  // namespace

int main(int argc, char** argv) {
  const auto shipped = gz_files(source_dir() / "scenarios" / "womd");
  if (shipped.empty()) std::cerr << "imapsim_bench_load: no scenes under scenarios/womd\n";
  for (const auto& f : shipped) {
    const std::string name = f.filename().string();
    benchmark::RegisterBenchmark(("BM_ParseJson/" + name).c_str(), parse_json, f)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_LoadGzip/" + name).c_str(), load_gzip, f)->Unit(benchmark::kMillisecond);
  }
  if (fs::is_directory(data_dir() / "womd" / "val"))
    benchmark::RegisterBenchmark("BM_ParseJsonAllVal", parse_all_val)->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
