// The inference-only policy step (agents/imap/fast_step.h) against the LibTorch-op step it
// replaces at inference: equal to 1e-5 for every variant of both architectures on batches with padding agents and
// masked map points; with autograd on ImapNet::step must still be the torch path, bit for bit;
// weight changes must reach the fast step.
#include "agents/imap/fast_step.h"

#include "agents/imap/avx512_switch.h"
#include "tests/agents/imap/kernel_path.h"

#include <gtest/gtest.h>

#include "agents/imap/imap_model.h"

namespace imapsim::imap {
using namespace learning;  // the window, tensor and loss helpers the IMAP code is built on
namespace {

constexpr double kTol = 1e-5;

struct Inputs {
  torch::Tensor states, attr, mask, hidden, points, pmask;
};

// b scenes of a agents (the last two of each scene padding: garbage states and hidden, mask 0;
// scene 0 keeps all but one), l polylines of p points (the last point of every polyline and the
// last polyline of scene 1 masked; with b > 2 scene 2 has no map at all).
Inputs random_inputs(long b, long a, long l, long p, std::uint64_t seed, long hidden = 64) {
  torch::manual_seed(static_cast<std::int64_t>(seed));
  Inputs in;
  in.states = torch::randn({b, a, 5}) * 10.0;
  auto heading = torch::rand({b, a}) * 6.28;
  in.states.select(-1, 2).copy_(torch::cos(heading));
  in.states.select(-1, 3).copy_(torch::sin(heading));
  in.states.select(-1, 4).abs_();
  in.attr = torch::zeros({b, a, kAgentAttrDim});
  in.attr.select(-1, 0).fill_(4.5), in.attr.select(-1, 1).fill_(2.0);
  for (long i = 0; i < a; ++i) in.attr.select(1, i).select(-1, 2 + i % kNumAgentTypes).fill_(1.0);
  in.mask = torch::ones({b, a});
  in.mask.narrow(1, a - 2, 2).zero_();
  in.mask[0][a - 2] = 1.0;
  in.states.mul_(1.0 + 999.0 * (1.0 - in.mask).unsqueeze(-1));  // padding carries garbage
  in.hidden = torch::randn({b, a, hidden}) * 0.5;
  in.points = torch::randn({b, l, p, kMapPointDim}) * 20.0;
  in.pmask = torch::ones({b, l, p});
  in.pmask.select(2, p - 1).zero_();
  if (b > 1) in.pmask[1][l - 1].zero_();
  if (b > 2) in.pmask[2].zero_();
  return in;
}

ImapNet make_net(Variant v, ImapConfig c = {}) {
  torch::manual_seed(3);
  c.variant = v;
  ImapNet net(c);
  net->eval();
  return net;
}

double max_diff(const torch::Tensor& x, const torch::Tensor& y) { return (x - y).abs().max().item<double>(); }

// The fast path (ImapNet::step with autograd off) against torch_step, both under `Guard`.
template <class Guard>
void expect_fast_equals_torch(ImapNet& net, const Inputs& in) {
  Guard guard;
  const auto map = net->encode_map(in.points, in.pmask);
  ASSERT_TRUE(net->uses_fast_step(in.states, in.attr, in.mask, in.hidden, map));
  const auto fast = net->step(in.states, in.attr, in.mask, in.hidden, map);
  const auto ref = net->torch_step(in.states, in.attr, in.mask, in.hidden, map);
  ASSERT_EQ(fast.mu.sizes(), ref.mu.sizes());
  ASSERT_EQ(fast.hidden.sizes(), ref.hidden.sizes());
  EXPECT_LE(max_diff(fast.mu, ref.mu), kTol);
  EXPECT_LE(max_diff(fast.hidden, ref.hidden), kTol);
  // Masked agents keep their hidden state exactly, as in the torch path.
  const auto keep = (in.mask < 0.5).unsqueeze(-1).expand_as(in.hidden);
  EXPECT_TRUE(torch::equal(fast.hidden.masked_select(keep), in.hidden.masked_select(keep)));
  EXPECT_FALSE(fast.mu.requires_grad());
}

// Every variant of both architectures (the paper's letter and the local one).
struct Arch {
  Variant variant;
  bool local;
};
class FastStepVariants : public ::testing::TestWithParam<Arch> {
 protected:
  ImapNet net(ImapConfig c = {}) {
    c.local = GetParam().local;
    return make_net(GetParam().variant, c);
  }
};

TEST_P(FastStepVariants, EqualsTheTorchStepOnPaddedBatchesOf1And5) {
  torch::set_num_threads(1);
  auto net = this->net();
  for (long b : {1L, 5L}) {
    SCOPED_TRACE(b);
    const auto in = random_inputs(b, 8, 12, 6, 10 + b);
    expect_fast_equals_torch<torch::NoGradGuard>(net, in);
    expect_fast_equals_torch<c10::InferenceMode>(net, in);
  }
}

// With and without the AVX-512 kernels (avx512_switch.h; where the CPU has them).
TEST_P(FastStepVariants, EqualsTheTorchStepWithEitherGemmPath) {
  torch::set_num_threads(1);
  auto net = this->net();
  const auto in = random_inputs(9, 8, 12, 6, 31);
  for (const bool avx512 : {false, true}) {
    SCOPED_TRACE(avx512);
    fast::ScopedKernelPath path(avx512);
    EXPECT_EQ(fast::avx512_kernels_enabled(), avx512 && fast::avx512_kernels_supported());
    expect_fast_equals_torch<c10::InferenceMode>(net, in);
  }
}

TEST_P(FastStepVariants, EqualsTheTorchStepAtOtherSizesAndOnTwoThreads) {
  ImapConfig c;
  c.hidden = 24, c.gnn_width = 8, c.embed = 32, c.intent_heads = 4, c.gnn_iterations = 3, c.damping = 0.3;
  auto net = this->net(c);
  const auto in = random_inputs(7, 5, 3, 4, 21, c.hidden);
  torch::set_num_threads(2);  // scenes split over two threads
  expect_fast_equals_torch<c10::InferenceMode>(net, in);
  torch::set_num_threads(1);
  expect_fast_equals_torch<c10::InferenceMode>(net, in);
}

TEST_P(FastStepVariants, NonContiguousInputsTakeTheFastPathToo) {
  torch::set_num_threads(1);
  auto net = this->net();
  auto in = random_inputs(3, 6, 5, 4, 31);
  // states of one time step of a [B, A, T, 5] window, as rollout's history encoding passes them
  auto window = torch::randn({3, 6, 4, 5});
  window.select(2, 1).copy_(in.states);
  in.states = window.select(2, 1);
  ASSERT_FALSE(in.states.is_contiguous());
  in.hidden = in.hidden.transpose(0, 1).contiguous().transpose(0, 1);
  expect_fast_equals_torch<torch::NoGradGuard>(net, in);
}

// With autograd on, step is torch_step: the same values bit for bit and the same gradients.
TEST_P(FastStepVariants, GradModeRunsTheTorchPathBitForBit) {
  torch::set_num_threads(1);
  auto net = this->net();
  const auto in = random_inputs(5, 8, 12, 6, 41);
  const auto map = net->encode_map(in.points, in.pmask);
  EXPECT_FALSE(net->uses_fast_step(in.states, in.attr, in.mask, in.hidden, map));
  auto grads = [&](bool via_step) {
    net->zero_grad();
    const auto out = via_step ? net->step(in.states, in.attr, in.mask, in.hidden, map)
                              : net->torch_step(in.states, in.attr, in.mask, in.hidden, map);
    EXPECT_TRUE(out.mu.requires_grad());
    (out.mu.square().sum() + out.hidden.sum()).backward({}, /*retain_graph=*/true);
    std::vector<torch::Tensor> g{out.mu.detach().clone(), out.hidden.detach().clone()};
    for (const auto& p : net->parameters())
      g.push_back(p.grad().defined() ? p.grad().clone() : torch::zeros_like(p));
    return g;
  };
  const auto a = grads(true), b = grads(false);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(torch::equal(a[k], b[k])) << k;
}

INSTANTIATE_TEST_SUITE_P(AllVariants, FastStepVariants,
                         ::testing::Values(Arch{Variant::kNoInteract, false}, Arch{Variant::kInteract, false},
                                           Arch{Variant::kMap, false}, Arch{Variant::kNoInteract, true},
                                           Arch{Variant::kInteract, true}, Arch{Variant::kMap, true}),
                         [](const auto& info) {
                           return std::string(info.param.local ? "local_" : "paper_") + std::string(to_string(info.param.variant));
                         });

// The local map attention of the fast step sees the agent-relative geometry: moving one agent
// next to a lane changes its output as the torch path says (not only through the scene-level
// keys), and the attention diagnostics, which only the torch path records, turn the fast path off.
TEST(FastStep, LocalMapGeometryFollowsTheAgentAndStatsUseTheTorchPath) {
  torch::set_num_threads(1);
  ImapConfig c;
  c.local = true;
  auto net = make_net(Variant::kMap, c);
  auto in = random_inputs(2, 6, 5, 4, 71);
  torch::NoGradGuard g;
  const auto map = net->encode_map(in.points, in.pmask);
  const auto before = net->step(in.states, in.attr, in.mask, in.hidden, map);
  in.states[0][0][0] += 3.0;  // agent 0 of scene 0 moves 3 m
  const auto after = net->step(in.states, in.attr, in.mask, in.hidden, map);
  const auto ref = net->torch_step(in.states, in.attr, in.mask, in.hidden, map);
  EXPECT_GT(max_diff(before.mu[0][0], after.mu[0][0]), 1e-4);
  EXPECT_LE(max_diff(after.mu, ref.mu), kTol);
  AttentionStats stats;
  net->set_attention_stats(&stats);
  EXPECT_FALSE(net->uses_fast_step(in.states, in.attr, in.mask, in.hidden, map));
  net->step(in.states, in.attr, in.mask, in.hidden, map);
  EXPECT_GT(stats.map_agents, 0);
  net->set_attention_stats(nullptr);
  EXPECT_TRUE(net->uses_fast_step(in.states, in.attr, in.mask, in.hidden, map));
}

// The fast step reads the parameters in place: an optimizer step (which writes through
// Tensor::data(), bypassing the version counter), an in-place edit of one element and a copy_
// from another model all reach it.
TEST(FastStep, NoticesWeightChanges) {
  torch::set_num_threads(1);
  auto net = make_net(Variant::kMap);
  const auto in = random_inputs(2, 6, 5, 4, 51);
  auto run = [&] {
    torch::NoGradGuard g;
    const auto map = net->encode_map(in.points, in.pmask);
    const auto fast = net->step(in.states, in.attr, in.mask, in.hidden, map);
    const auto ref = net->torch_step(in.states, in.attr, in.mask, in.hidden, map);
    EXPECT_LE(max_diff(fast.mu, ref.mu), kTol);
    EXPECT_LE(max_diff(fast.hidden, ref.hidden), kTol);
    return fast.mu;
  };
  const auto mu0 = run();

  // An optimizer step on a loss through the torch path (grad mode on).
  torch::optim::SGD sgd(net->parameters(), torch::optim::SGDOptions(0.5));
  {
    const auto map = net->encode_map(in.points, in.pmask);
    const auto out = net->step(in.states, in.attr, in.mask, in.hidden, map);
    out.mu.sum().backward();
    sgd.step();
  }
  const auto mu1 = run();
  EXPECT_GT(max_diff(mu0, mu1), 1e-4);

  // One element of one weight, changed in place.
  {
    torch::NoGradGuard g;
    net->named_parameters()["intent_qkv.weight"][0][0].add_(3.0);
  }
  const auto mu2 = run();
  EXPECT_GT(max_diff(mu1, mu2), 0.0);

  // Another model's parameters copied in: the outputs become that model's.
  torch::manual_seed(99);
  ImapConfig c;
  ImapNet other(c);
  {
    torch::NoGradGuard g;
    auto mine = net->named_parameters();
    for (const auto& p : other->named_parameters()) mine[p.key()].copy_(p.value());
  }
  const auto mu3 = run();
  torch::NoGradGuard g;
  const auto map = other->encode_map(in.points, in.pmask);
  EXPECT_LE(max_diff(mu3, other->torch_step(in.states, in.attr, in.mask, in.hidden, map).mu), kTol);
}

// Inside a TransposedWeights scope the steps read the copy made when it opened: the same outputs
// (to the tolerance; a product of at most 16 rows may sum in another order), a weight written
// inside the scope is not seen, one written after it closes is; a scope for another network
// changes nothing; without the AVX-512 kernels the scope is a no-op.
TEST(FastStep, TransposedWeightsScopeReadsOneCopyOfTheWeights) {
  if (!fast::avx512_path_runs_here()) GTEST_SKIP() << "this CPU has no AVX-512F: the scope is a no-op here";
  torch::set_num_threads(1);
  for (const bool local : {false, true}) {
    SCOPED_TRACE(local ? "local" : "paper");
    ImapConfig c;
    c.local = local;
    auto net = make_net(Variant::kMap, c);
    auto other = make_net(Variant::kInteract, c);
    torch::NoGradGuard g;
    for (const long b : {1L, 3L}) {
      const auto in = random_inputs(b, 8, 12, 6, 61 + b);
      const auto map = net->encode_map(in.points, in.pmask);
      const auto step = [&] { return net->step(in.states, in.attr, in.mask, in.hidden, map); };
      const auto outside = step();
      const auto ref = net->torch_step(in.states, in.attr, in.mask, in.hidden, map);
      auto head = net->named_parameters()["head3.weight"];
      const auto saved = head.clone();
      {
        const FastImapStep::TransposedWeights mine(*net);
        ASSERT_TRUE(mine.active());
        const FastImapStep::TransposedWeights theirs(*other);  // inner, for another network
        const auto inside = step();
        EXPECT_LE(max_diff(inside.mu, ref.mu), kTol);
        EXPECT_LE(max_diff(inside.hidden, ref.hidden), kTol);
        EXPECT_LE(max_diff(inside.mu, outside.mu), kTol);
        head.mul_(3.0);  // not seen inside the scope
        EXPECT_TRUE(torch::equal(step().mu, inside.mu));
      }
      EXPECT_GT(max_diff(step().mu, outside.mu), 1e-3);  // seen once it has closed
      head.copy_(saved);
      EXPECT_TRUE(torch::equal(step().mu, outside.mu));
      {
        fast::ScopedKernelPath portable(false);
        const FastImapStep::TransposedWeights none(*net);
        EXPECT_FALSE(none.active());
      }
    }
  }
}

TEST(FastStep, UnsupportedInputsFallBackToTheTorchPath) {
  torch::set_num_threads(1);
  auto net = make_net(Variant::kInteract);
  net->to(torch::kFloat64);
  auto in = random_inputs(2, 4, 3, 3, 61);
  for (auto* t : {&in.states, &in.attr, &in.mask, &in.hidden, &in.points, &in.pmask}) *t = t->to(torch::kFloat64);
  torch::NoGradGuard g;
  const auto map = net->encode_map(in.points, in.pmask);
  EXPECT_FALSE(net->uses_fast_step(in.states, in.attr, in.mask, in.hidden, map));
  const auto out = net->step(in.states, in.attr, in.mask, in.hidden, map);
  EXPECT_EQ(out.mu.scalar_type(), torch::kFloat64);
  EXPECT_TRUE(torch::equal(out.mu, net->torch_step(in.states, in.attr, in.mask, in.hidden, map).mu));
}

}  // namespace
}  // namespace imapsim::imap
