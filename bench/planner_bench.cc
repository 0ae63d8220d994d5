// Planner cost: wall time of one plan() of ILF-MPC (Algorithm 1) and IBR-MPC (Algorithm 2) with
// the IMAP policy predicting 8 agents, and of the non-interactive baseline (constant velocity),
// at the paper's settings (M = 128 samples, 30 iterations, 5 s = 50 steps) and at a reduced
// setting (M = 32, 10 iterations, 3 s = 30 steps), with the paper's architecture and with the
// local one the shipped models use. The machine's sgemm rate (torch::mm of
// 1024 x 1024 floats, 1 and 2 threads) is measured in the same binary so that plan times can be
// related to the machine ("seconds per plan at X GFLOP/s").
//
// The network is untrained (random weights, fixed seed): the cost of a forward pass does not
// depend on the weights. The scene is synthetic: 8 agents with 11 history steps and 96 map
// segments of 20 points (the dataset's defaults), all valid; road edges every 0.5 m as an edge
// distance field (so every reward term of reward.h is on except the adversarial one).
#include <benchmark/benchmark.h>

#include <torch/torch.h>

#include "learning/baseline_predictors.h"
#include "planners/ibr_mpc.h"
#include "planners/ilf_mpc.h"
#include "agents/imap/imap_predictor.h"

namespace {

using namespace imapsim;
using namespace imapsim::planners;

void BM_Sgemm1024(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  torch::manual_seed(0);
  const auto a = torch::randn({1024, 1024}), b = torch::randn({1024, 1024});
  c10::InferenceMode guard;
  for (auto _ : state) {
    auto c = torch::mm(a, b);
    benchmark::DoNotOptimize(c.data_ptr<float>());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * 1024 * 1024 * 1024 * 1e-9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel("threads " + std::to_string(state.range(0)));
}
BENCHMARK(BM_Sgemm1024)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

PlanningProblem synthetic_problem(long agents) {
  torch::manual_seed(1);
  const long t = 11, l = 96, p = 20;
  PlanningProblem pr;
  auto& s = pr.scene.scene;
  // Agents on a 3-lane road around the ego, driving along +x at 8-12 m/s.
  s.states = torch::zeros({1, agents, t, 5});
  for (long i = 0; i < agents; ++i) {
    const double x0 = i == 0 ? 0.0 : (i % 2 ? 1.0 : -1.0) * (8.0 + 6.0 * i), y0 = 3.5 * ((i % 3) - 1);
    const double v = 8.0 + (i % 5);
    for (long k = 0; k < t; ++k) {
      s.states[0][i][k] = torch::tensor({static_cast<float>(x0 + v * 0.1 * (k - 10)), static_cast<float>(y0), 1.0f,
                                         0.0f, static_cast<float>(v)});
    }
  }
  s.valid = torch::ones({1, agents, t});
  s.attr = torch::zeros({1, agents, learning::kAgentAttrDim});
  s.attr.select(-1, 0).fill_(4.5), s.attr.select(-1, 1).fill_(2.0), s.attr.select(-1, 2).fill_(1.0);
  s.map_points = torch::randn({1, l, p, learning::kMapPointDim}) * 20.0;
  s.map_mask = torch::ones({1, l, p});
  pr.scene.current = 10;
  pr.scene.history_steps = 10;
  pr.scene.ego_index = 0;
  pr.reward.reference = torch::tensor({{-50.0f, 3.5f}, {150.0f, 3.5f}});
  pr.reward.target_heading_rad = 0.0;
  // Road edges of the 3-lane road sampled every 0.5 m as in WOMD, as a distance field.
  std::vector<double> edges;
  for (double x = -150.0; x < 150.0; x += 0.5)
    for (double y : {-5.25, 5.25}) edges.insert(edges.end(), {x, y, x + 0.5, y});
  pr.reward.road_edge_field = EdgeField(torch::tensor(edges, torch::kFloat64).reshape({-1, 4}), 0.0, 0.0);
  return pr;
}

struct Setting {
  int samples, iterations, horizon;
};
constexpr Setting kPaper{128, 30, 50};
constexpr Setting kReduced{32, 10, 30};

MpcConfig mpc_of(const Setting& s) {
  MpcConfig c;
  c.horizon = s.horizon;
  c.cem.samples = s.samples;
  c.cem.elites = std::max(2, s.samples / 8);
  c.seed = 1;
  return c;
}

// local: the architecture the shipped models use (agents/imap/imap_model.h: ImapConfig::local),
// else the paper's letter; the local one costs about twice the FLOPs per step.
imap::ImapNet random_net(bool local) {
  torch::manual_seed(11);
  imap::ImapConfig config;
  config.local = local;
  imap::ImapNet net(config);
  net->eval();
  return net;
}

// range(0): 0 paper, 1 reduced; range(1): torch threads; range(2) (ILF, IBR): 1 for the local
// architecture.
void run_plans(benchmark::State& state, Planner& planner, const PlanningProblem& problem, const Setting& s) {
  PlanResult r;
  for (auto _ : state) {
    r = planner.plan(problem);
    benchmark::DoNotOptimize(r.actions.data_ptr<float>());
  }
  state.counters["policy_rows"] = static_cast<double>(r.predictor_rows);
  // Convergence of the last plan: CEM iterations until the elite-mean reward stays within 1% of
  // its final value (an untrained network and a synthetic scene: a cost figure, not a quality one).
  state.counters["iters_to_1pct"] = iterations_to_within(r.record.elite_mean_rewards(), 0.01);
  state.counters["policy_steps"] = static_cast<double>(r.predictor_rows) * s.horizon;
  state.SetLabel("M " + std::to_string(s.samples) + ", iters " + std::to_string(s.iterations) + ", H " +
                 std::to_string(s.horizon) + ", 8 agents, threads " + std::to_string(state.range(1)) +
                 (state.range(2) != 0 ? ", local architecture" : ""));
}

void BM_IlfPlan(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(1)));
  const Setting s = state.range(0) == 0 ? kPaper : kReduced;
  IlfConfig c;
  c.mpc = mpc_of(s);
  c.iterations = s.iterations;
  IlfMpc planner(c, std::make_shared<imap::ImapPredictor>(random_net(state.range(2) != 0)));
  run_plans(state, planner, synthetic_problem(8), s);
}
BENCHMARK(BM_IlfPlan)
    ->ArgsProduct({{0}, {1, 2}, {0, 1}})
    ->ArgsProduct({{1}, {1, 2}, {0, 1}})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

void BM_IbrPlan(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(1)));
  const Setting s = state.range(0) == 0 ? kPaper : kReduced;
  IbrConfig c;
  c.mpc = mpc_of(s);
  c.outer_iterations = s.iterations;
  c.cem_iterations = 1;
  IbrMpc planner(c, std::make_shared<imap::ImapPredictor>(random_net(state.range(2) != 0)));
  run_plans(state, planner, synthetic_problem(8), s);
}
BENCHMARK(BM_IbrPlan)
    ->ArgsProduct({{0, 1}, {1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

// The non-interactive baseline: the same CEM and reward, constant-velocity predictions (the
// cost of CEM sampling, the ego unicycle and the reward alone).
void BM_CvMpcPlan(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(1)));
  const Setting s = state.range(0) == 0 ? kPaper : kReduced;
  IlfConfig c;
  c.mpc = mpc_of(s);
  c.iterations = s.iterations;
  IlfMpc planner(c, std::make_shared<learning::ConstantVelocityPredictor>());
  run_plans(state, planner, synthetic_problem(8), s);
}
BENCHMARK(BM_CvMpcPlan)->Args({0, 1, 0})->Args({1, 1, 0})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
