// The local architecture (ImapConfig::local): the skip path that makes every interaction
// variant contain No Interact., the distance priors that make InterGNN, IntentAttention and
// MapAttention local from the first step, and the differentiable agent-relative map geometry.
#include <gtest/gtest.h>

#include "agents/imap/imap_model.h"
#include "learning/torch_unicycle.h"

namespace imapsim::imap {
using namespace learning;  // the window, tensor and loss helpers the IMAP code is built on
namespace {

ImapNet local_net(Variant v, std::uint64_t seed = 5) {
  torch::manual_seed(seed);
  ImapConfig c;
  c.variant = v;
  c.local = true;
  ImapNet net(c);
  net->eval();
  return net;
}

torch::Tensor vehicles(long b, long a) {
  auto attr = torch::zeros({b, a, kAgentAttrDim});
  attr.select(-1, 0).fill_(4.5), attr.select(-1, 1).fill_(2.0);
  attr.select(-1, 2 + static_cast<int>(AgentType::kVehicle)).fill_(1.0);
  return attr;
}

// A row of agents along +x at the given positions, heading +x at 10 m/s.
torch::Tensor row_at(const std::vector<double>& xs) {
  auto s = torch::zeros({1, static_cast<long>(xs.size()), kStateDim});
  for (std::size_t i = 0; i < xs.size(); ++i) {
    s[0][static_cast<long>(i)][kX] = xs[i];
    s[0][static_cast<long>(i)][kCos] = 1.0;
    s[0][static_cast<long>(i)][kSpeed] = 10.0;
  }
  return s;
}

// Straight polylines along +x at the given lateral offsets, 20 points 0.5 m apart from x0.
struct Map {
  torch::Tensor points, mask;
};
Map lanes_at(const std::vector<double>& ys, double x0 = -5.0) {
  const long l = static_cast<long>(ys.size()), p = 20;
  Map m;
  m.points = torch::zeros({1, l, p, kMapPointDim});
  m.mask = torch::ones({1, l, p});
  for (long i = 0; i < l; ++i)
    for (long k = 0; k < p; ++k) {
      auto f = m.points[0][i][k];
      f[0] = x0 + 0.5 * k, f[1] = ys[static_cast<std::size_t>(i)], f[2] = 1.0;
      f[4 + kNumLightClasses + static_cast<int>(RoadType::kLane)] = 1.0;
    }
  return m;
}

PolicyStep step(ImapNet& net, const torch::Tensor& s, const Map& map) {
  torch::NoGradGuard g;
  const long b = s.size(0), a = s.size(1);
  auto enc = net->encode_map(map.points, map.mask);
  return net->step(s, vehicles(b, a), torch::ones({b, a}), torch::zeros({b, a, 64}), enc);
}

TEST(LocalImap, EveryInteractionVariantContainsNoInteractExactly) {
  auto full = local_net(Variant::kMap, 5);
  auto solo = local_net(Variant::kNoInteract, 6);
  {
    torch::NoGradGuard g;
    // Same skip path, GRU and head; the interaction outputs switched off.
    auto fp = full->named_parameters(), sp = solo->named_parameters();
    for (const auto& kv : sp) sp[kv.key()].copy_(fp[kv.key()]);
    for (const char* name : {"gnn_dec.weight", "gnn_dec.bias", "intent_out.weight", "intent_out.bias",
                             "map_v.weight", "map_v.bias", "map_geo_value.weight", "map_geo_value.bias"})
      fp[name].zero_();
  }
  auto s = row_at({0.0, 12.0, -20.0, 35.0});
  const Map map = lanes_at({0.0, 3.5, -3.5});
  const auto a = step(full, s, map), b = step(solo, s, map);
  EXPECT_TRUE(torch::allclose(a.mu, b.mu, 1e-6, 1e-6)) << a.mu - b.mu;
  EXPECT_TRUE(torch::allclose(a.hidden, b.hidden, 1e-6, 1e-6));
  // With its interaction weights back, the full model does see the others.
  auto full2 = local_net(Variant::kMap, 5);
  EXPECT_FALSE(torch::allclose(step(full2, s, map).mu, b.mu, 1e-4, 1e-4));
}

// Agent 0 at the origin; the others at 8 m and 45 m ahead. Removing the near one must move agent
// 0's output more than removing the far one: the distance prior makes this hold from the start.
TEST(LocalImap, DroppingTheNearestAgentMattersMoreThanDroppingTheFarthest) {
  for (Variant v : {Variant::kInteract, Variant::kMap})
    for (std::uint64_t seed : {1, 2, 3}) {
      auto net = local_net(v, seed);
      const Map map = lanes_at({0.0});
      const auto all = step(net, row_at({0.0, 8.0, 45.0}), map).hidden[0][0];
      const auto no_near = step(net, row_at({0.0, 45.0}), map).hidden[0][0];
      const auto no_far = step(net, row_at({0.0, 8.0}), map).hidden[0][0];
      const double near_effect = (all - no_near).norm().item<double>();
      const double far_effect = (all - no_far).norm().item<double>();
      EXPECT_GT(near_effect, far_effect) << to_string(v) << " seed " << seed;
    }
}

TEST(LocalImap, MapAttentionPutsItsTopWeightOnTheLaneUnderTheAgent) {
  auto net = local_net(Variant::kMap);
  // The agent's lane at y = 0 among lanes 3.5 m and 20-60 m away, in shuffled order.
  const Map map = lanes_at({40.0, 3.5, -20.0, 0.0, 60.0, -3.5});
  AttentionStats stats;
  net->set_attention_stats(&stats);
  step(net, row_at({0.0}), map);
  net->set_attention_stats(nullptr);
  ASSERT_EQ(stats.map_agents, 1);
  EXPECT_EQ(stats.map_top_within_2m, 1.0);
  EXPECT_NEAR(stats.map_uniform_entropy, std::log(6.0), 1e-6);  // float logs
  EXPECT_LT(stats.map_entropy, stats.map_uniform_entropy);
  EXPECT_GT(stats.map_top_weight, 1.0 / 6.0);
}

TEST(LocalImap, MapGeometryIsDifferentiableInTheAgentState) {
  auto net = local_net(Variant::kMap);
  net->train();
  const Map map = lanes_at({0.0, 3.5});
  auto s = row_at({0.0, 10.0}).requires_grad_(true);
  auto enc = net->encode_map(map.points, map.mask);
  auto out = net->step(s, vehicles(1, 2), torch::ones({1, 2}), torch::zeros({1, 2, 64}), enc);
  EXPECT_FALSE(net->uses_fast_step(s, vehicles(1, 2), torch::ones({1, 2}), torch::zeros({1, 2, 64}), enc));
  out.mu.sum().backward();
  auto g = s.grad();
  ASSERT_TRUE(g.defined());
  EXPECT_TRUE(torch::isfinite(g).all().item<bool>());
  EXPECT_GT(g.select(-1, kY).abs().sum().item<double>(), 0.0);  // lateral offset to the lanes
}

TEST(LocalImap, EdgesAreInTheReceiversFrame) {
  // With the skip path and the node encoder's weights switched off, an +Interact. step sees the
  // scene only through receiver-frame edges and distances: rotating and translating the scene
  // changes nothing.
  auto net = local_net(Variant::kInteract);
  {
    torch::NoGradGuard g;
    auto p = net->named_parameters();
    for (const char* name : {"solo1.weight", "solo1.bias", "solo2.weight", "solo2.bias", "node_enc.weight"})
      p[name].zero_();
  }
  auto s = row_at({0.0, 9.0, 30.0});
  s[0][1][kY] = 3.0;
  const double yaw = 0.7, tx = 13.0, ty = -4.0, c = std::cos(yaw), sn = std::sin(yaw);
  auto s2 = s.clone();
  auto x = s.select(-1, kX), y = s.select(-1, kY), hc = s.select(-1, kCos), hs = s.select(-1, kSin);
  s2.select(-1, kX).copy_(c * x - sn * y + tx), s2.select(-1, kY).copy_(sn * x + c * y + ty);
  s2.select(-1, kCos).copy_(c * hc - sn * hs), s2.select(-1, kSin).copy_(sn * hc + c * hs);
  const Map map = lanes_at({0.0});
  const auto a = step(net, s, map), b = step(net, s2, map);
  EXPECT_TRUE(torch::allclose(a.hidden, b.hidden, 1e-5, 1e-5)) << a.hidden - b.hidden;
  // And the edges are not blind: moving agent 1 sideways changes agent 0.
  auto s3 = s.clone();
  s3[0][1][kY] = -3.0;
  EXPECT_FALSE(torch::allclose(a.hidden[0][0], step(net, s3, map).hidden[0][0], 1e-6, 1e-6));
}

}  // namespace
}  // namespace imapsim::imap
