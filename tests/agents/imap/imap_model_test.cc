#include "agents/imap/imap_model.h"

#include <gtest/gtest.h>

#include "agents/imap/rollout.h"

namespace imapsim::imap {
using namespace learning;  // the window, tensor and loss helpers the IMAP code is built on
namespace {

constexpr double kTol = 1e-5;

struct Inputs {
  torch::Tensor states, attr, mask, hidden, points, pmask;
};

Inputs random_inputs(long b, long a, long l, long p, std::uint64_t seed) {
  torch::manual_seed(seed);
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
  in.hidden = torch::randn({b, a, 64}) * 0.5;
  in.points = torch::randn({b, l, p, kMapPointDim}) * 20.0;
  in.pmask = torch::ones({b, l, p});
  return in;
}

// Every test of ImapVariants runs on the paper's architecture and on the local one.
struct ModelKind {
  Variant variant;
  bool local;
};

ImapNet make_net(ModelKind kind) {
  torch::manual_seed(3);
  ImapConfig c;
  c.variant = kind.variant;
  c.local = kind.local;
  ImapNet net(c);
  net->eval();
  return net;
}

PolicyStep run(ImapNet& net, const Inputs& in) {
  torch::NoGradGuard g;
  auto map = net->encode_map(in.points, in.pmask);
  return net->step(in.states, in.attr, in.mask, in.hidden, map);
}

class ImapVariants : public ::testing::TestWithParam<ModelKind> {};

TEST_P(ImapVariants, ShapesAndActionsInsideBounds) {
  auto net = make_net(GetParam());
  const auto in = random_inputs(3, 5, 7, 6, 1);
  const auto out = run(net, in);
  ASSERT_EQ(out.mu.sizes(), (std::vector<long>{3, 5, 2}));
  ASSERT_EQ(out.hidden.sizes(), (std::vector<long>{3, 5, 64}));
  auto a = net->action(out.mu * 100.0, ActionMode::kMean);
  EXPECT_LE(a.select(-1, 0).abs().max().item<double>(), 5.0);
  EXPECT_LE(a.select(-1, 1).abs().max().item<double>(), 1.0);
  auto gen = at::detail::createCPUGenerator(7);
  auto s1 = net->action(out.mu, ActionMode::kSample, gen);
  auto gen2 = at::detail::createCPUGenerator(7);
  EXPECT_TRUE(torch::equal(s1, net->action(out.mu, ActionMode::kSample, gen2)));  // seeded
  EXPECT_FALSE(torch::allclose(s1, net->action(out.mu, ActionMode::kMean)));
}

TEST_P(ImapVariants, PermutingAgentsPermutesOutputs) {
  auto net = make_net(GetParam());
  const auto in = random_inputs(2, 6, 5, 4, 2);
  const auto perm = torch::tensor({3, 0, 5, 1, 4, 2}, torch::kLong);
  Inputs p = in;
  p.states = in.states.index_select(1, perm), p.attr = in.attr.index_select(1, perm);
  p.mask = in.mask.index_select(1, perm), p.hidden = in.hidden.index_select(1, perm);
  const auto a = run(net, in), b = run(net, p);
  EXPECT_TRUE(torch::allclose(a.mu.index_select(1, perm), b.mu, kTol, kTol));
  EXPECT_TRUE(torch::allclose(a.hidden.index_select(1, perm), b.hidden, kTol, kTol));
}

TEST_P(ImapVariants, PaddingAgentsChangesNothing) {
  auto net = make_net(GetParam());
  const auto in = random_inputs(2, 4, 5, 4, 4);
  Inputs p = in;
  auto junk = random_inputs(2, 3, 1, 1, 9);  // padded agents carry garbage, masked out
  p.states = torch::cat({in.states, junk.states * 1000.0}, 1);
  p.attr = torch::cat({in.attr, junk.attr}, 1);
  p.mask = torch::cat({in.mask, torch::zeros({2, 3})}, 1);
  p.hidden = torch::cat({in.hidden, junk.hidden}, 1);
  const auto a = run(net, in), b = run(net, p);
  EXPECT_TRUE(torch::allclose(a.mu, b.mu.narrow(1, 0, 4), kTol, kTol));
  EXPECT_TRUE(torch::allclose(a.hidden, b.hidden.narrow(1, 0, 4), kTol, kTol));
  // A masked agent keeps its hidden state.
  EXPECT_TRUE(torch::equal(b.hidden.narrow(1, 4, 3), junk.hidden));
}

TEST_P(ImapVariants, MaskedAgentInfluencesNoOne) {
  auto net = make_net(GetParam());
  auto in = random_inputs(1, 5, 5, 4, 5);
  in.mask[0][2] = 0.0;
  Inputs moved = in;
  moved.states = in.states.clone();
  moved.states[0][2] = torch::tensor({-10000.0, -10000.0, 0.3, 0.1, 55.0});
  moved.hidden = in.hidden.clone();
  moved.hidden[0][2] = torch::randn({64}) * 5.0;
  const auto a = run(net, in), b = run(net, moved);
  for (long i : {0L, 1L, 3L, 4L}) EXPECT_TRUE(torch::allclose(a.mu[0][i], b.mu[0][i], kTol, kTol)) << i;
}

TEST_P(ImapVariants, OthersInfluenceEachOtherOnlyWithInteraction) {
  auto net = make_net(GetParam());
  const auto in = random_inputs(1, 4, 5, 4, 6);
  Inputs moved = in;
  moved.states = in.states.clone();
  moved.states[0][3][0] += 3.0;  // move agent 3
  const auto a = run(net, in), b = run(net, moved);
  const bool same = torch::allclose(a.mu[0][0], b.mu[0][0], 1e-7, 1e-7);
  EXPECT_EQ(same, GetParam().variant == Variant::kNoInteract);
}

TEST_P(ImapVariants, PaddedPolylinePointsAndPolylinesChangeNothing) {
  auto net = make_net(GetParam());
  auto in = random_inputs(2, 3, 4, 5, 7);
  in.pmask.select(2, 4).zero_();  // last point of every polyline is padding
  in.pmask[1][3].zero_();         // polyline 3 of scene 1 is padding
  in.points = in.points * in.pmask.unsqueeze(-1);
  Inputs garbage = in;
  garbage.points = in.points + (1.0 - in.pmask.unsqueeze(-1)) * 777.0;
  Inputs more = in;  // two extra padded polylines
  more.points = torch::cat({in.points, torch::randn({2, 2, 5, kMapPointDim})}, 1);
  more.pmask = torch::cat({in.pmask, torch::zeros({2, 2, 5})}, 1);
  const auto a = run(net, in), b = run(net, garbage), c = run(net, more);
  EXPECT_TRUE(torch::allclose(a.mu, b.mu, kTol, kTol));
  EXPECT_TRUE(torch::allclose(a.mu, c.mu, kTol, kTol));
  if (GetParam().variant == Variant::kMap) {  // the map matters for the full model
    Inputs other = in;
    other.points = in.points.clone();
    other.points.narrow(-1, 0, 2).add_(5.0);
    EXPECT_FALSE(torch::allclose(a.mu, run(net, other).mu, 1e-6, 1e-6));
  }
}

INSTANTIATE_TEST_SUITE_P(All, ImapVariants,
                         ::testing::Values(ModelKind{Variant::kNoInteract, false}, ModelKind{Variant::kInteract, false},
                                           ModelKind{Variant::kMap, false}, ModelKind{Variant::kNoInteract, true},
                                           ModelKind{Variant::kInteract, true}, ModelKind{Variant::kMap, true}),
                         [](const auto& info) {
                           return std::string(to_string(info.param.variant)) + (info.param.local ? "_local" : "");
                         });

TEST(ImapModel, ParsesVariantNames) {
  bool nlls = true;
  EXPECT_EQ(parse_variant("map", &nlls), Variant::kMap);
  EXPECT_FALSE(nlls);
  EXPECT_EQ(parse_variant("map_nlls", &nlls), Variant::kMap);
  EXPECT_TRUE(nlls);
  EXPECT_EQ(parse_variant("no_interact"), Variant::kNoInteract);
  EXPECT_EQ(parse_variant("interact"), Variant::kInteract);
  EXPECT_FALSE(parse_variant("full"));
}

}  // namespace
}  // namespace imapsim::imap
