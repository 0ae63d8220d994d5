// SAMPP network and model files: shapes, agent permutation equivariance, masking, plan
// conditioning, save/load and error messages.
#include "agents/sampp/sampp.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include "agents/imap/model_io.h"
#include "tests/support/expect_error.h"
#include "tests/support/test_data.h"

namespace imapsim::sampp {
namespace {

namespace fs = std::filesystem;

constexpr int kCurrent = 10;
constexpr int kT = 41;

SamppConfig tiny(SamppVariant v) {
  SamppConfig c;
  c.variant = v;
  c.embed = 8, c.hidden = 16, c.heads = 2;
  return c;
}

SamppNet make_net(SamppVariant v, std::uint64_t seed = 3) {
  torch::manual_seed(seed);
  SamppNet net(tiny(v));
  net->eval();
  return net;
}

// A random but plausible scene: agents on a 60 m square with unit headings, every sample valid.
learning::SceneTensors random_scene(long b, long a, std::uint64_t seed = 7) {
  auto g = at::detail::createCPUGenerator(seed);
  learning::SceneTensors s;
  auto xy = torch::rand({b, a, kT, 2}, g) * 60.0 - 30.0;
  auto yaw = torch::rand({b, a, kT, 1}, g) * 6.28;
  auto v = torch::rand({b, a, kT, 1}, g) * 15.0;
  s.states = torch::cat({xy, torch::cos(yaw), torch::sin(yaw), v}, -1);
  s.valid = torch::ones({b, a, kT});
  s.attr = torch::zeros({b, a, 6});
  s.attr.select(-1, 0).fill_(4.5), s.attr.select(-1, 1).fill_(2.0), s.attr.select(-1, 2).fill_(1.0);
  s.map_points = torch::zeros({b, 1, 1, learning::kMapPointDim});
  s.map_mask = torch::zeros({b, 1, 1});
  return s;
}

learning::SceneTensors select_agents(const learning::SceneTensors& s, const torch::Tensor& idx) {
  learning::SceneTensors o = s;
  o.states = s.states.index_select(1, idx), o.valid = s.valid.index_select(1, idx);
  o.attr = s.attr.index_select(1, idx);
  return o;
}

TEST(SamppNet, OutputShapeAndFinite) {
  for (auto v : {SamppVariant::kPlain, SamppVariant::kPlan}) {
    auto net = make_net(v);
    const auto out = predict_positions(net, random_scene(3, 5), kCurrent);
    EXPECT_EQ(out.sizes(), (std::vector<int64_t>{3, 5, 30, 2})) << to_string(v);
    EXPECT_TRUE(torch::isfinite(out).all().item<bool>()) << to_string(v);
  }
}

TEST(SamppNet, PermutingAgentsPermutesOutputs) {
  const auto scene = random_scene(2, 6);
  // The plan variant singles out agent 0 (the ego): permute the others only.
  const auto perm_all = torch::tensor({4, 2, 0, 5, 1, 3}, torch::kLong);
  const auto perm_others = torch::tensor({0, 4, 2, 5, 1, 3}, torch::kLong);
  for (auto v : {SamppVariant::kPlain, SamppVariant::kPlan}) {
    auto net = make_net(v);
    const auto& perm = v == SamppVariant::kPlain ? perm_all : perm_others;
    const auto base = predict_positions(net, scene, kCurrent);
    const auto permuted = predict_positions(net, select_agents(scene, perm), kCurrent);
    EXPECT_TRUE(torch::allclose(permuted, base.index_select(1, perm), 1e-5, 1e-4)) << to_string(v);
    // and the outputs do depend on the agent (not a constant).
    EXPECT_FALSE(torch::allclose(base.select(1, 1), base.select(1, 2), 1e-3, 1e-3));
  }
}

TEST(SamppNet, MaskedAgentChangesNothingForTheOthers) {
  for (auto v : {SamppVariant::kPlain, SamppVariant::kPlan}) {
    auto net = make_net(v);
    auto scene = random_scene(2, 5);
    scene.valid.select(1, 3).zero_();  // agent 3 is padding
    const auto base = predict_positions(net, scene, kCurrent);
    auto other = scene;
    other.states = scene.states.clone();
    other.states.select(1, 3).normal_().mul_(1000.0);  // garbage in the padded slot
    other.attr = scene.attr.clone();
    other.attr.select(1, 3).fill_(7.0);
    const auto changed = predict_positions(net, other, kCurrent);
    const auto keep = torch::tensor({0, 1, 2, 4}, torch::kLong);
    EXPECT_TRUE(torch::equal(changed.index_select(1, keep), base.index_select(1, keep))) << to_string(v);
    // Dropping the padded slot altogether gives the same predictions too.
    const auto dropped = predict_positions(net, select_agents(scene, keep), kCurrent);
    EXPECT_TRUE(torch::allclose(dropped, base.index_select(1, keep), 1e-5, 1e-4)) << to_string(v);
    // A present agent does influence the others (the attention is not a no-op).
    auto present = scene;
    present.valid = scene.valid.clone();
    present.valid.select(1, 3).fill_(1.0);
    const auto with = predict_positions(net, present, kCurrent);
    EXPECT_FALSE(torch::allclose(with.index_select(1, keep), base.index_select(1, keep), 1e-6, 1e-6));
  }
}

TEST(SamppNet, EgoFutureConditionsOnlyThePlanVariant) {
  const auto scene = random_scene(2, 4);
  auto changed = scene;
  changed.states = scene.states.clone();
  // A different ego future: steps after the current one only (the history is untouched).
  changed.states.select(1, 0).narrow(1, kCurrent + 1, kT - kCurrent - 1).narrow(-1, 0, 2).add_(8.0);
  const auto others = torch::tensor({1, 2, 3}, torch::kLong);
  auto plain = make_net(SamppVariant::kPlain);
  EXPECT_TRUE(torch::equal(predict_positions(plain, scene, kCurrent), predict_positions(plain, changed, kCurrent)));
  auto plan = make_net(SamppVariant::kPlan);
  const auto a = predict_positions(plan, scene, kCurrent), b = predict_positions(plan, changed, kCurrent);
  EXPECT_GT((a.index_select(1, others) - b.index_select(1, others)).abs().max().item<double>(), 1e-4);
  // The plan variant reports the given future for the ego.
  EXPECT_TRUE(torch::equal(b.select(1, 0), changed.states.select(1, 0).narrow(1, kCurrent + 1, 30).narrow(-1, 0, 2)));
}

TEST(SamppNet, PlanVariantNeedsTheFuture) {
  auto plan = make_net(SamppVariant::kPlan);
  auto scene = random_scene(1, 3);
  scene.states = scene.states.narrow(2, 0, kCurrent + 5), scene.valid = scene.valid.narrow(2, 0, kCurrent + 5);
  EXPECT_HAS(testing::error_of([&] { predict_positions(plan, scene, kCurrent); }), "ego's future");
  auto plain = make_net(SamppVariant::kPlain);
  EXPECT_EQ(predict_positions(plain, scene, kCurrent).size(2), 30);  // needs only the history
}

TEST(SamppModelFile, RoundTripGivesIdenticalOutputs) {
  const auto dir = testing::temp_dir();
  const auto scene = random_scene(2, 5);
  for (auto v : {SamppVariant::kPlain, SamppVariant::kPlan}) {
    auto net = make_net(v, 11);
    learning::WindowConfig w;
    w.max_agents = 5;
    const fs::path path = dir / (std::string(to_string(v)) + ".pt");
    save_sampp(path, net, w, R"({"note":"hello"})");
    EXPECT_TRUE(is_sampp_model_file(path));
    auto loaded = load_sampp(path);
    EXPECT_EQ(loaded.config.variant, v);
    EXPECT_EQ(loaded.config.hidden, 16);
    EXPECT_EQ(loaded.config.heads, 2);
    EXPECT_EQ(loaded.window.max_agents, 5);
    EXPECT_HAS(loaded.record_json, "hello");
    EXPECT_TRUE(torch::equal(predict_positions(net, scene, kCurrent), predict_positions(loaded.net, scene, kCurrent)));
  }
}

TEST(SamppModelFile, ErrorsNameTheFile) {
  const auto dir = testing::temp_dir();
  const auto garbage = testing::write_file(dir / "garbage.pt", "this is not a torch archive");
  EXPECT_FALSE(is_sampp_model_file(garbage));
  auto msg = testing::error_of([&] { load_sampp(garbage); });
  EXPECT_HAS(msg, "garbage.pt");
  EXPECT_HAS(msg, "not a LibTorch archive");

  EXPECT_FALSE(is_sampp_model_file(dir / "missing.pt"));
  msg = testing::error_of([&] { load_sampp(dir / "missing.pt"); });
  EXPECT_HAS(msg, "missing.pt");
  EXPECT_HAS(msg, "does not exist");

  // An IMAP model file is a valid archive but not a SAMPP model.
  torch::manual_seed(0);
  imap::ImapConfig ic;
  ic.variant = imap::Variant::kNoInteract;
  imap::ImapNet imap_net(ic);
  const fs::path imap_path = dir / "imap_model.pt";
  imap::save_model(imap_path, imap_net, learning::WindowConfig{});
  EXPECT_FALSE(is_sampp_model_file(imap_path));
  msg = testing::error_of([&] { load_sampp(imap_path); });
  EXPECT_HAS(msg, "imap_model.pt");
  EXPECT_HAS(msg, "imapsim-imap-v1");

  // A SAMPP header whose sizes do not match the stored parameters.
  auto net = make_net(SamppVariant::kPlain);
  torch::serialize::OutputArchive ar;
  net->save(ar);
  SamppConfig wrong = net->config();
  wrong.hidden = 32;
  ar.write("imapsim_header", c10::IValue(sampp_header_json(wrong, learning::WindowConfig{}, "{}")));
  const fs::path mismatch = dir / "mismatch.pt";
  ar.save_to(mismatch.string());
  EXPECT_TRUE(is_sampp_model_file(mismatch));  // a peek at the tag only
  msg = testing::error_of([&] { load_sampp(mismatch); });
  EXPECT_HAS(msg, "mismatch.pt");
  EXPECT_HAS(msg, "parameters do not match");

  // A header field of the wrong type is named.
  SamppConfig cfg;
  learning::WindowConfig wc;
  msg = testing::error_of([&] {
    parse_sampp_header(R"({"format":"imapsim-sampp-v1","variant":"sampp","embed":8.5})", "hdr.pt", &cfg, &wc, nullptr);
  });
  EXPECT_HAS(msg, "hdr.pt");
  EXPECT_HAS(msg, "'embed' is not an integer");
  msg = testing::error_of([&] {
    parse_sampp_header(R"({"format":"imapsim-sampp-v1","variant":"sampp_xl"})", "hdr.pt", &cfg, &wc, nullptr);
  });
  EXPECT_HAS(msg, "sampp_xl");
}

}  // namespace
}  // namespace imapsim::sampp
