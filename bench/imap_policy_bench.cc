// IMAP policy throughput in inference mode (c10::InferenceMode): one batched policy step
// (InterGNN + IntentAttention + MapAttention + GRU + head) for 1, 128 and 1024 scenes x 8 agents
// with the map encoded beforehand (once per scene, as in ILF-MPC), for each variant, by the
// model's LibTorch-op step (ImapNet::torch_step, "ref": what ImapNet::step ran at inference
// before agents/imap/fast_step.h) and by ImapNet::step ("fast": in inference mode it runs the
// inference-only step of fast_step.h on the same weights); plus map encoding and the 30-step
// rollout of 128 candidates (through ImapNet::step, so on the fast path); and the fast step with
// and without its AVX-512 kernels (avx512_switch.h), with both GEMM paths' rates, so that one run
// gives the before/after and the machine's sgemm rate.
// Counters: agent_steps/s (scenes x agents per step, per second); the time column is the
// latency of one batched step. Target (issue 15): the +Map 128 x 8 step in at most 3 ms on one
// thread.
//
// Before timing, main() checks that the fast step equals the torch step to 1e-5 (mu and hidden)
// for every variant and batch, and exits non-zero when it does not.
//
// Threads: the label says the torch intra-op thread count (torch::set_num_threads); the fast
// step splits its scenes over those threads. Debian's libtorch 1.13 runs its GEMMs in OpenBLAS
// (pthread build), whose own pool is sized by OPENBLAS_NUM_THREADS when the library loads
// (printed at start). Run with OPENBLAS_NUM_THREADS=1: with both pools at 2 threads on 2 cores
// they oversubscribe the cores and every 2-thread case gets slower, the model's as well.
//
// IMAPSIM_BENCH_PROFILE=DIR: no timing; writes LibTorch profiler traces of the map 128 x 8 step
// (ref and fast) to DIR and prints the fast step's time per stage.
#include <benchmark/benchmark.h>

#include <malloc.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <tuple>
#include <vector>

#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include "agents/imap/avx512_switch.h"
#include "agents/imap/fast_gemm.h"
#include "agents/imap/fast_step.h"
#include "agents/imap/imap_model.h"
#include "agents/imap/rollout.h"

namespace {

using namespace imapsim::imap;
using namespace imapsim::learning;

constexpr long kAgents = 8, kPolylines = 64, kPoints = 20;

struct Fixture {
  ImapNet net{nullptr};
  torch::Tensor states, attr, mask, hidden;
  MapEncoding map;
  HistoryEncoding enc;
};

Fixture make(Variant v, long scenes, bool local = false, long agents = kAgents, long polylines = kPolylines,
             long points = kPoints) {
  torch::manual_seed(0);
  ImapConfig c;
  c.variant = v;
  c.local = local;
  Fixture f;
  f.net = ImapNet(c);
  f.net->eval();
  f.states = torch::randn({scenes, agents, 5}) * 10.0;
  auto h = torch::rand({scenes, agents}) * 6.28;
  f.states.select(-1, 2).copy_(torch::cos(h)), f.states.select(-1, 3).copy_(torch::sin(h));
  f.attr = torch::zeros({scenes, agents, kAgentAttrDim});
  f.attr.select(-1, 0).fill_(4.5), f.attr.select(-1, 1).fill_(2.0), f.attr.select(-1, 2).fill_(1.0);
  f.mask = torch::ones({scenes, agents});
  f.hidden = torch::randn({scenes, agents, c.hidden});
  torch::NoGradGuard g;
  f.map = f.net->encode_map(torch::randn({scenes, polylines, points, kMapPointDim}) * 10.0,
                            torch::ones({scenes, polylines, points}));
  f.enc.hidden = f.hidden, f.enc.mu = torch::zeros({scenes, agents, 2}), f.enc.state0 = f.states;
  f.enc.mask = f.mask, f.enc.attr = f.attr, f.enc.map = f.map;
  return f;
}

// The fixtures are large (1024 scenes of 64 x 20 map points): one per (variant, batch, architecture).
Fixture& fixture(Variant v, long scenes, bool local = false) {
  static std::map<std::tuple<int, long, bool>, Fixture> all;
  auto key = std::make_tuple(static_cast<int>(v), scenes, local);
  auto it = all.find(key);
  if (it == all.end()) it = all.emplace(key, make(v, scenes, local)).first;
  return it->second;
}

// Args: variant, scenes, threads, fast (0/1), local architecture (0/1).
void BM_ImapPolicyStep(benchmark::State& state) {
  const auto v = static_cast<Variant>(state.range(0));
  const long scenes = state.range(1);
  const int threads = static_cast<int>(state.range(2));
  const bool fast = state.range(3) != 0, local = state.range(4) != 0;
  torch::set_num_threads(threads);
  auto& f = fixture(v, scenes, local);
  c10::InferenceMode guard;
  if (fast && !f.net->uses_fast_step(f.states, f.attr, f.mask, f.hidden, f.map)) {
    state.SkipWithError("ImapNet::step does not take the fast path here");
    return;
  }
  for (auto _ : state) {
    auto out = fast ? f.net->step(f.states, f.attr, f.mask, f.hidden, f.map)
                    : f.net->torch_step(f.states, f.attr, f.mask, f.hidden, f.map);
    benchmark::DoNotOptimize(out.mu.data_ptr<float>());
  }
  state.counters["agent_steps/s"] =
      benchmark::Counter(static_cast<double>(scenes * kAgents), benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(std::string(local ? "local " : "paper ") + std::string(to_string(v)) + " " + std::to_string(scenes) + "x" + std::to_string(kAgents) +
                 (fast ? " fast" : " ref") + ", threads " + std::to_string(threads));
}

void step_args(benchmark::internal::Benchmark* b) {
  for (Variant v : {Variant::kMap, Variant::kInteract, Variant::kNoInteract})
    for (long scenes : {1L, 128L, 1024L})
      for (int threads : {1, 2})
        for (int fast : {0, 1})
          for (int local : {0, 1}) b->Args({static_cast<int>(v), scenes, threads, fast, local});
}
BENCHMARK(BM_ImapPolicyStep)->Apply(step_args)->Unit(benchmark::kMillisecond)->MinTime(0.5);

// The fast step with and without its AVX-512 kernels (avx512_switch.h: fast_gemm.h's GEMM and
// fast_math.h's transcendentals), before/after in one run: args variant, scenes, local
// architecture (0/1), kernels (0: BLAS and ATen, as before them; 1: AVX-512, skipped on a CPU
// without AVX-512F). One thread.
void BM_ImapPolicyStepKernels(benchmark::State& state) {
  const auto v = static_cast<Variant>(state.range(0));
  const long scenes = state.range(1);
  const bool local = state.range(2) != 0, avx512 = state.range(3) != 0;
  if (avx512 && !fast::avx512_kernels_supported()) {
    state.SkipWithError("this CPU has no AVX-512F");
    return;
  }
  torch::set_num_threads(1);
  auto& f = fixture(v, scenes, local);
  const bool initial = fast::avx512_kernels_enabled();
  fast::set_avx512_kernels_enabled(avx512);
  c10::InferenceMode guard;
  for (auto _ : state) {
    auto out = f.net->step(f.states, f.attr, f.mask, f.hidden, f.map);
    benchmark::DoNotOptimize(out.mu.data_ptr<float>());
  }
  fast::set_avx512_kernels_enabled(initial);
  state.counters["agent_steps/s"] =
      benchmark::Counter(static_cast<double>(scenes * kAgents), benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(std::string(local ? "local " : "paper ") + std::string(to_string(v)) + " " + std::to_string(scenes) +
                 "x" + std::to_string(kAgents) + (avx512 ? " fast, AVX-512 kernels" : " fast, BLAS + ATen") + ", threads 1");
}
BENCHMARK(BM_ImapPolicyStepKernels)
    ->ArgsProduct({{static_cast<int>(Variant::kMap)}, {128, 1024}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.5);

// The machine's GEMM rate on the step's commonest shapes (a 192-wide layer on a block of 64 scenes
// x 8 agents; an edge layer, 32 x 32, on its 4096 pairs) and on IBR-MPC's one-scene batches (the
// GRU's hidden product on 8 agents, which takes the dot-product tiles; a 32-wide layer on 8 and
// 40 rows, which take the transposed weight), per path: args m, n, k, path.
void BM_FastGemm(benchmark::State& state) {
  const long m = state.range(0), n = state.range(1), k = state.range(2);
  const bool avx512 = state.range(3) != 0;
  if (avx512 && !fast::avx512_kernels_supported()) {
    state.SkipWithError("this CPU has no AVX-512F");
    return;
  }
  const bool initial = fast::avx512_kernels_enabled();
  fast::set_avx512_kernels_enabled(avx512);
  std::vector<float> a(static_cast<std::size_t>(m * k), 0.5f), w(static_cast<std::size_t>(n * k), 0.25f),
      c(static_cast<std::size_t>(m * n));
  for (auto _ : state) {
    fast::gemm_nt(m, n, k, a.data(), k, w.data(), k, 1.0f, c.data(), n);
    benchmark::DoNotOptimize(c.data());
  }
  fast::set_avx512_kernels_enabled(initial);
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * m * n * k * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(avx512 ? "AVX-512 kernel" : "BLAS");
}
BENCHMARK(BM_FastGemm)
    ->ArgsProduct({{512}, {192}, {192}, {0, 1}})
    ->ArgsProduct({{4096}, {32}, {32}, {0, 1}})
    ->ArgsProduct({{8}, {576}, {192}, {0, 1}})
    ->ArgsProduct({{8, 40}, {32}, {32}, {0, 1}});

void BM_ImapMapEncoding(benchmark::State& state) {
  torch::set_num_threads(1);
  auto f = make(Variant::kMap, 1, false, 8, 96, 20);
  auto pts = torch::randn({1, 96, 20, kMapPointDim});
  auto pm = torch::ones({1, 96, 20});
  c10::InferenceMode guard;
  for (auto _ : state) {
    auto m = f.net->encode_map(pts, pm);
    benchmark::DoNotOptimize(m.embedding.data_ptr<float>());
  }
  state.SetLabel("1 scene, 96 x 20 points, threads 1");
}
BENCHMARK(BM_ImapMapEncoding)->Unit(benchmark::kMillisecond);

void BM_ImapRollout30(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  auto& f = fixture(Variant::kMap, 128);
  RolloutOptions o;
  o.horizon = 30;
  o.forced_mask = torch::zeros({128, kAgents});
  o.forced_mask.select(1, 0).fill_(1.0);  // the ego candidates are teacher-forced
  o.forced_states = torch::randn({128, kAgents, 30, 5});
  c10::InferenceMode guard;
  for (auto _ : state) {
    auto r = rollout(f.net, f.enc, o);
    benchmark::DoNotOptimize(r.states.data_ptr<float>());
  }
  state.counters["agent_steps/s"] =
      benchmark::Counter(128.0 * kAgents * 30, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel("map 128x8 x 30 steps (ImapNet::step: fast), threads " + std::to_string(state.range(0)));
}
BENCHMARK(BM_ImapRollout30)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The fast step must be the model's step: checked on every variant and batch before timing.
bool fast_step_matches() {
  torch::set_num_threads(1);
  bool ok = true;
  for (const bool local : {false, true})
  for (Variant v : {Variant::kMap, Variant::kInteract, Variant::kNoInteract})
    for (long scenes : {1L, 128L, 1024L}) {
      auto& f = fixture(v, scenes, local);
      c10::InferenceMode guard;
      // Some agents masked, so the masking paths are compared too.
      auto mask = f.mask.clone();
      mask.select(1, kAgents - 1).zero_();
      if (!f.net->uses_fast_step(f.states, f.attr, mask, f.hidden, f.map)) {
        std::printf("ImapNet::step does not take the fast path for %s %ld x %ld\n",
                    std::string(to_string(v)).c_str(), scenes, kAgents);
        ok = false;
        continue;
      }
      const auto ref = f.net->torch_step(f.states, f.attr, mask, f.hidden, f.map);
      const auto got = f.net->step(f.states, f.attr, mask, f.hidden, f.map);
      const double dmu = (ref.mu - got.mu).abs().max().item<double>();
      const double dh = (ref.hidden - got.hidden).abs().max().item<double>();
      std::printf("fast step vs torch step: %-5s %-11s %4ld x %ld: max |d mu| %.2e, max |d hidden| %.2e\n",
                  local ? "local" : "paper", std::string(to_string(v)).c_str(), scenes, kAgents, dmu, dh);
      if (!(dmu <= 1e-5 && dh <= 1e-5)) ok = false;
    }
  return ok;
}

// IMAPSIM_BENCH_PROFILE=DIR: instead of timing, writes a chrome trace (legacy LibTorch profiler)
// of 20 map 128 x 8 steps, torch and fast, to DIR/step_{ref,fast}.json, to see where time goes.
int profile(const std::string& dir) {
  torch::set_num_threads(1);
  for (const bool local : {false, true}) {
  std::filesystem::create_directories(dir + (local ? "/local" : ""));  // the traces' folders
  auto& f = fixture(Variant::kMap, 128, local);
  c10::InferenceMode guard;
  auto run = [&](bool use_fast) {
    return use_fast ? f.net->step(f.states, f.attr, f.mask, f.hidden, f.map)
                    : f.net->torch_step(f.states, f.attr, f.mask, f.hidden, f.map);
  };
  for (const bool use_fast : {false, true}) {
    for (int k = 0; k < 5; ++k) run(use_fast);
    {
      torch::autograd::profiler::RecordProfile rec(dir + (local ? "/local" : "") +
                                                   (use_fast ? "/step_fast.json" : "/step_ref.json"));
      for (int k = 0; k < 20; ++k) run(use_fast);
    }
  }
  // The fast step's stages, unprofiled, one thread: at 128 scenes (ILF-MPC's batches) and at one
  // (IBR-MPC's).
  for (const long scenes : {128L, 1L}) {
    auto& g = fixture(Variant::kMap, scenes, local);
    const int steps = scenes == 1 ? 2000 : 50;
    FastStepProfile stages;
    set_fast_step_profile(&stages);
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < steps; ++k) g.net->step(g.states, g.attr, g.mask, g.hidden, g.map);
    const double total =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / steps;
    set_fast_step_profile(nullptr);
    std::printf("fast step %smap %ldx8, 1 thread: %.4f ms per step\n", local ? "local " : "", scenes, total);
    for (int s = 0; s < FastStepProfile::kStages; ++s)
      if (stages.ms[s] > 0) std::printf("  %-20s %.4f ms\n", FastStepProfile::kNames[s], stages.ms[s] / steps);
  }
  }
  return 0;
}

// IMAPSIM_BENCH_FAST_STEPS=N: only N fast steps of the local map model, 128 x 8, one thread, and
// no checks: a short, clean run for perf or callgrind (valgrind needs OPENBLAS_CORETYPE=Haswell
// and ATEN_CPU_CAPABILITY=avx2, as it does not run AVX-512).
int fast_steps_only(int n) {
  torch::set_num_threads(1);
  auto& f = fixture(Variant::kMap, 128, true);
  c10::InferenceMode guard;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < n; ++k) benchmark::DoNotOptimize(f.net->step(f.states, f.attr, f.mask, f.hidden, f.map).mu.data_ptr<float>());
  std::printf("%d fast steps, local map 128x8: %.3f ms each\n", n,
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / std::max(n, 1));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // As apps/main.cc: keep LibTorch's freed megabytes in the heap instead of returning them to
  // the kernel and faulting them in again on the next step (the model's step allocates its
  // [B, A, A, 32] temporaries afresh on every call).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  if (const char* dir = std::getenv("IMAPSIM_BENCH_PROFILE"); dir && *dir) return profile(dir);
  if (const char* n = std::getenv("IMAPSIM_BENCH_FAST_STEPS"); n && *n) return fast_steps_only(std::atoi(n));
  const char* ob = std::getenv("OPENBLAS_NUM_THREADS");
  const char* core = std::getenv("OPENBLAS_CORETYPE");
  std::printf("OPENBLAS_NUM_THREADS=%s, OPENBLAS_CORETYPE=%s, torch %s, fast-step kernels: %s\n", ob ? ob : "(unset)",
              core ? core : "(unset)", TORCH_VERSION, fast::avx512_kernels_enabled() ? "AVX-512 kernels" : "BLAS + ATen");
  if (!fast_step_matches()) {
    std::fprintf(stderr, "imap_policy_bench: the fast step differs from ImapNet::step by more than 1e-5\n");
    return 1;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
