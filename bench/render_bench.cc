// Rendering throughput on a real WOMD scene (the busiest shipped one: a large intersection with
// 41 agents), following the ego, stepping through its log so that consecutive frames differ
// as in a real episode:
//   BM_Render/<W>/<H>        OsmesaRenderer::render only (describe_log_step included)
//   BM_RenderEncode/<W>/<H>  render + H.264 encoding to an MP4 (default VideoOptions)
// One core: llvmpipe runs in the calling thread (LP_NUM_THREADS=0 unless set) and x264 with
// threads=1. Goal: >= 100 frames/s at 512x512 with encoding (10x real time at 10 Hz).
//   imapsim_bench_render --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "bench/bench_data.h"
#include "env/draw/scene_drawing.h"
#include "env/io/scenario_loader.h"
#include "render/mp4_writer.h"
#include "render/osmesa_renderer.h"

namespace {

namespace fs = std::filesystem;

using imapsim::bench::data_dir;

const imapsim::Scenario& scene() {
  static const imapsim::Scenario s =
      imapsim::load_scenario(data_dir() / "womd" / "val" / "tfrecord-00000-of-01000_325.json.gz");
  return s;
}

imapsim::RenderOptions options(const benchmark::State& state) {
  imapsim::RenderOptions o;
  o.width = static_cast<int>(state.range(0));
  o.height = static_cast<int>(state.range(1));
  o.show_ids = true;
  return o;
}

void BM_Render(benchmark::State& state) {
  const imapsim::Scenario& s = scene();
  imapsim::OsmesaRenderer renderer(options(state));
  int step = 0;
  for (auto _ : state) {
    const imapsim::RgbImage img = renderer.render(imapsim::describe_log_step(s, step));
    benchmark::DoNotOptimize(img.rgb.data());
    step = (step + 1) % s.num_steps;
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_RenderEncode(benchmark::State& state) {
  const imapsim::Scenario& s = scene();
  imapsim::OsmesaRenderer renderer(options(state));
  const fs::path path = fs::temp_directory_path() / "imapsim_render_bench.mp4";
  {
    imapsim::Mp4Writer video(path, renderer.width(), renderer.height(), imapsim::VideoOptions{});
    int step = 0;
    for (auto _ : state) {
      video.write(renderer.render(imapsim::describe_log_step(s, step)));
      step = (step + 1) % s.num_steps;
    }
    video.close();  // the encoder's delayed frames are part of the cost
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["MB"] = static_cast<double>(fs::file_size(path)) / 1e6;
  fs::remove(path);
}

BENCHMARK(BM_Render)->Args({512, 512})->Args({1920, 1080})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderEncode)->Args({512, 512})->Args({1920, 1080})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);  // before the first GL context
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
