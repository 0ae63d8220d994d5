// IMAP policy throughput: one batched policy step (InterGNN + IntentAttention + MapAttention +
// GRU + head) for 128 scenes x 8 agents, map encoded beforehand (once per scene, as in ILF-MPC),
// and the 30-step rollout of 128 candidates. Target (issue): the step under 5 ms on 2 cores.
#include <benchmark/benchmark.h>

#include <torch/torch.h>

#include "agents/imap/imap_model.h"
#include "agents/imap/rollout.h"

namespace {

using namespace imapsim::imap;

struct Fixture {
  ImapNet net{nullptr};
  torch::Tensor states, attr, mask, hidden;
  MapEncoding map;
  HistoryEncoding enc;
};

Fixture make(Variant v, long scenes, long agents, long polylines, long points) {
  torch::manual_seed(0);
  ImapConfig c;
  c.variant = v;
  Fixture f;
  f.net = ImapNet(c);
  f.net->eval();
  f.states = torch::randn({scenes, agents, 5}) * 10.0;
  f.attr = torch::zeros({scenes, agents, kAgentAttrDim});
  f.mask = torch::ones({scenes, agents});
  f.hidden = torch::randn({scenes, agents, c.hidden});
  torch::NoGradGuard g;
  f.map = f.net->encode_map(torch::randn({scenes, polylines, points, kMapPointDim}),
                            torch::ones({scenes, polylines, points}));
  f.enc.hidden = f.hidden, f.enc.mu = torch::zeros({scenes, agents, 2}), f.enc.state0 = f.states;
  f.enc.mask = f.mask, f.enc.attr = f.attr, f.enc.map = f.map;
  return f;
}

void BM_ImapPolicyStep(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(1)));
  const auto v = static_cast<Variant>(state.range(0));
  auto f = make(v, 128, 8, 64, 20);
  c10::InferenceMode guard;
  for (auto _ : state) {
    auto out = f.net->step(f.states, f.attr, f.mask, f.hidden, f.map);
    benchmark::DoNotOptimize(out.mu.data_ptr<float>());
  }
  state.SetLabel(std::string(to_string(v)) + " 128x8, threads " + std::to_string(state.range(1)));
}
BENCHMARK(BM_ImapPolicyStep)
    ->Args({static_cast<int>(Variant::kMap), 1})
    ->Args({static_cast<int>(Variant::kMap), 2})
    ->Args({static_cast<int>(Variant::kInteract), 1})
    ->Args({static_cast<int>(Variant::kNoInteract), 1})
    ->Unit(benchmark::kMillisecond);

void BM_ImapMapEncoding(benchmark::State& state) {
  torch::set_num_threads(1);
  auto f = make(Variant::kMap, 1, 8, 96, 20);
  auto pts = torch::randn({1, 96, 20, kMapPointDim});
  auto pm = torch::ones({1, 96, 20});
  c10::InferenceMode guard;
  for (auto _ : state) {
    auto m = f.net->encode_map(pts, pm);
    benchmark::DoNotOptimize(m.embedding.data_ptr<float>());
  }
}
BENCHMARK(BM_ImapMapEncoding)->Unit(benchmark::kMillisecond);

void BM_ImapRollout30(benchmark::State& state) {
  torch::set_num_threads(1);
  auto f = make(Variant::kMap, 128, 8, 64, 20);
  RolloutOptions o;
  o.horizon = 30;
  o.forced_mask = torch::zeros({128, 8});
  o.forced_mask.select(1, 0).fill_(1.0);  // the ego candidates are teacher-forced
  o.forced_states = torch::randn({128, 8, 30, 5});
  c10::InferenceMode guard;
  for (auto _ : state) {
    auto r = rollout(f.net, f.enc, o);
    benchmark::DoNotOptimize(r.states.data_ptr<float>());
  }
}
BENCHMARK(BM_ImapRollout30)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
