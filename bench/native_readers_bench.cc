// Reading speed of the native dataset readers (MB/s of file bytes):
//   BM_TfRecordFraming       TFRecord framing + CRC-32C checks only
//   BM_TfRecordScenarios     framing + proto parse + conversion to Scenario (+ choose_ego)
//   BM_LyftZarrScenes        l5kit zarr: .zarray parse + blosc decompression + conversion
// Inputs: $IMAPSIM_DATA (default ../shared/data next to the source tree). Set
// IMAPSIM_BENCH_TFRECORD=FILE to stream another file instead (e.g. a 1 GB concatenation of
// val.tfrecord: it is read record by record, so memory stays at one record).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "bench/bench_data.h"
#include "env/io/lyft_zarr/lyft_zarr.h"
#include "env/io/womd_tfrecord/womd_tfrecord.h"

namespace {

namespace fs = std::filesystem;

using imapsim::bench::data_dir;

std::string tfrecord_path() {
  if (const char* env = std::getenv("IMAPSIM_BENCH_TFRECORD"); env && *env) return env;
  return (data_dir() / "womd_tfrecord" / "val.tfrecord").string();
}

void BM_TfRecordFraming(benchmark::State& state) {
  const std::string path = tfrecord_path();
  std::uint64_t bytes = 0;
  std::int64_t records = 0;
  std::string data;
  for (auto _ : state) {
    imapsim::TfRecordReader reader(path);
    while (reader.next(data)) ++records;
    bytes += reader.bytes_read();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  state.counters["records/s"] = benchmark::Counter(static_cast<double>(records), benchmark::Counter::kIsRate);
}

void BM_TfRecordScenarios(benchmark::State& state) {
  const std::string path = tfrecord_path();
  std::uint64_t bytes = 0;
  std::int64_t scenes = 0;
  imapsim::Scenario s;
  for (auto _ : state) {
    imapsim::WomdTfRecordStream stream(path);
    while (stream.next(s)) {
      ++scenes;
      benchmark::DoNotOptimize(s.tracks.data());
    }
    bytes += stream.bytes_read();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  state.counters["scenes/s"] = benchmark::Counter(static_cast<double>(scenes), benchmark::Counter::kIsRate);
}

std::uint64_t directory_bytes(const fs::path& dir) {
  std::uint64_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) n += e.file_size();
  return n;
}

void BM_LyftZarrScenes(benchmark::State& state) {
  const fs::path path = data_dir() / "lyft" / "single_scene.zarr";
  const std::uint64_t on_disk = directory_bytes(path);
  std::int64_t scenes = 0;
  std::int64_t agent_samples = 0;
  for (auto _ : state) {
    auto loaded = imapsim::load_lyft_zarr(path.string());
    scenes += static_cast<std::int64_t>(loaded.size());
    for (const auto& s : loaded)
      for (const auto& t : s.tracks) agent_samples += static_cast<std::int64_t>(std::count(t.valid.begin(), t.valid.end(), 1));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(on_disk) * state.iterations());
  state.counters["scenes/s"] = benchmark::Counter(static_cast<double>(scenes), benchmark::Counter::kIsRate);
  state.counters["samples/s"] = benchmark::Counter(static_cast<double>(agent_samples), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_TfRecordFraming)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TfRecordScenarios)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LyftZarrScenes)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
