#include "agents/imap/rollout.h"

#include <gtest/gtest.h>

#include "learning/torch_unicycle.h"

namespace imapsim::imap {
using namespace learning;  // the window, tensor and loss helpers the IMAP code is built on
namespace {

SceneTensors random_scene(long b, long a, long t, std::uint64_t seed) {
  torch::manual_seed(seed);
  SceneTensors s;
  s.states = torch::randn({b, a, t, 5}) * 5.0;
  auto h = torch::rand({b, a, t}) * 6.28;
  s.states.select(-1, kCos).copy_(torch::cos(h));
  s.states.select(-1, kSin).copy_(torch::sin(h));
  s.states.select(-1, kSpeed).abs_();
  s.valid = torch::ones({b, a, t});
  s.attr = torch::zeros({b, a, kAgentAttrDim});
  s.attr.select(-1, 0).fill_(4.5), s.attr.select(-1, 1).fill_(2.0), s.attr.select(-1, 2).fill_(1.0);
  s.map_points = torch::randn({b, 6, 5, kMapPointDim}) * 10.0;
  s.map_mask = torch::ones({b, 6, 5});
  return s;
}

ImapNet net_of(Variant v) {
  torch::manual_seed(11);
  ImapConfig c;
  c.variant = v;
  return ImapNet(c);
}

TEST(Rollout, ShapesAndDynamicsConsistency) {
  torch::NoGradGuard g;
  auto net = net_of(Variant::kMap);
  auto scene = random_scene(2, 3, 12, 1);
  auto enc = encode_history(net, scene, 10, 10);
  RolloutOptions o;
  o.horizon = 7;
  auto r = rollout(net, enc, o);
  ASSERT_EQ(r.states.sizes(), (std::vector<long>{2, 3, 7, 5}));
  ASSERT_EQ(r.actions.sizes(), (std::vector<long>{2, 3, 7, 2}));
  // The first predicted state is the unicycle applied to the current logged state.
  auto expect = unicycle_step(scene.states.select(2, 10), r.actions.select(2, 0), net->config().dynamics);
  EXPECT_TRUE(torch::allclose(r.states.select(2, 0), expect, 1e-6, 1e-6));
}

TEST(Rollout, HistoryIsTeacherForcedFromZeroHidden) {
  torch::NoGradGuard g;
  auto net = net_of(Variant::kInteract);
  auto scene = random_scene(1, 3, 12, 2);
  // Steps before the history window do not matter; history steps do.
  auto altered = scene;
  altered.states = scene.states.clone();
  altered.states.select(2, 0).add_(3.0);
  auto a = encode_history(net, scene, 11, 10), b = encode_history(net, altered, 11, 10);
  EXPECT_TRUE(torch::equal(a.hidden, b.hidden));
  altered.states.select(2, 5).add_(3.0);
  EXPECT_FALSE(torch::allclose(a.hidden, encode_history(net, altered, 11, 10).hidden));
  // An agent invalid at the current step does not exist: zero state and mask.
  scene.valid[0][1][11] = 0.0;
  auto c = encode_history(net, scene, 11, 10);
  EXPECT_EQ(c.mask[0][1].item<float>(), 0.0f);
  EXPECT_EQ(c.state0[0][1].abs().sum().item<float>(), 0.0f);
}

TEST(Rollout, ForcedAgentFollowsGivenStatesAndOthersReact) {
  torch::NoGradGuard g;
  auto net = net_of(Variant::kInteract);
  auto scene = random_scene(1, 3, 11, 3);
  auto enc = encode_history(net, scene, 10, 10);
  RolloutOptions o;
  o.horizon = 10;
  o.forced_mask = torch::tensor({{1.0, 0.0, 0.0}});
  o.forced_states = torch::randn({1, 3, 10, 5});
  auto r1 = rollout(net, enc, o);
  EXPECT_TRUE(torch::equal(r1.states[0][0], o.forced_states[0][0]));
  auto o2 = o;
  o2.forced_states = o.forced_states.clone();
  o2.forced_states[0][0].narrow(-1, 0, 2).add_(4.0);
  auto r2 = rollout(net, enc, o2);
  EXPECT_TRUE(torch::equal(r2.states[0][0], o2.forced_states[0][0]));
  // The first reacting step equals (the forced change enters the policy at step 1) ...
  EXPECT_TRUE(torch::allclose(r1.states[0][1][0], r2.states[0][1][0]));
  // ... later the others react to the forced ego.
  EXPECT_FALSE(torch::allclose(r1.states[0][1], r2.states[0][1], 1e-6, 1e-6));
}

// Without autograd the rollout writes its states and actions in place (and the policy steps on
// the fast path); with it, it runs the ops. Both give the same rollout, forced agent included.
TEST(Rollout, InPlaceInferenceRolloutEqualsTheOpPath) {
  for (const Variant v : {Variant::kNoInteract, Variant::kMap}) {
    auto net = net_of(v);
    auto scene = random_scene(2, 3, 11, 6);
    RolloutOptions o;
    o.horizon = 9;
    o.forced_mask = torch::tensor({{0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, 0.0f}});
    o.forced_states = torch::randn({2, 3, 9, 5});
    RolloutResult ops, in_place;
    {
      const auto enc = encode_history(net, scene, 10, 10);
      ops = rollout(net, enc, o);
      ASSERT_TRUE(ops.states.requires_grad());
    }
    {
      torch::NoGradGuard g;
      const auto enc = encode_history(net, scene, 10, 10);
      in_place = rollout(net, enc, o);
    }
    ASSERT_EQ(in_place.states.sizes(), ops.states.sizes());
    ASSERT_EQ(in_place.actions.sizes(), ops.actions.sizes());
    EXPECT_TRUE(torch::allclose(in_place.states, ops.states.detach(), 1e-4, 1e-4))
        << (in_place.states - ops.states.detach()).abs().max().item<double>();
    EXPECT_TRUE(torch::allclose(in_place.actions, ops.actions.detach(), 1e-4, 1e-4));
    EXPECT_TRUE(torch::equal(in_place.states[0][1], o.forced_states[0][1]));
  }
}

TEST(Rollout, RepeatedEncodingGivesTheSameRolloutPerCandidate) {
  torch::NoGradGuard g;
  auto net = net_of(Variant::kMap);
  auto scene = random_scene(2, 4, 11, 4);
  auto enc = encode_history(net, scene, 10, 10);
  RolloutOptions o;
  o.horizon = 5;
  auto single = rollout(net, enc, o);
  auto rep = repeat_encoding(enc, 3);
  ASSERT_EQ(rep.hidden.size(0), 6);
  auto many = rollout(net, rep, o);
  for (long c = 0; c < 3; ++c) {
    EXPECT_TRUE(torch::allclose(many.states[c], single.states[0], 1e-5, 1e-5));
    EXPECT_TRUE(torch::allclose(many.states[3 + c], single.states[1], 1e-5, 1e-5));
  }
}

TEST(Rollout, GradientsReachParametersThroughTheUnicycle) {
  auto net = net_of(Variant::kMap);
  auto scene = random_scene(1, 3, 11, 5);
  auto enc = encode_history(net, scene, 10, 10);
  RolloutOptions o;
  o.horizon = 4;
  auto r = rollout(net, enc, o);
  r.states.select(-1, kX).select(-1, 3).sum().backward();
  double total = 0.0;
  long with_grad = 0;
  for (const auto& p : net->named_parameters()) {
    if (!p.value().grad().defined()) continue;
    total += p.value().grad().abs().sum().item<double>();
    ++with_grad;
  }
  EXPECT_GT(total, 0.0);
  EXPECT_GT(with_grad, 10);
}

}  // namespace
}  // namespace imapsim::imap
