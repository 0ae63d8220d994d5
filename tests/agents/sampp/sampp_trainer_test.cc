// SAMPP training through the shared loop, on a few real WOMD scenes: the loss falls, runs are
// deterministic for a seed, a resumed run equals an uninterrupted one, the overwrite guard.
#include "agents/sampp/sampp_trainer.h"

#include <gtest/gtest.h>

#include "env/io/scenario_dir.h"
#include "agents/sampp/sampp.h"
#include "tests/support/expect_error.h"
#include "tests/support/test_data.h"

namespace imapsim::sampp {
namespace {

namespace fs = std::filesystem;

learning::WindowConfig small_window() {
  learning::WindowConfig w;
  w.max_agents = 6;
  w.max_polylines = 2;  // SAMPP reads no map
  w.points_per_segment = 4;
  return w;
}

// Three real training scenes (windows every 10 steps) and two for validation.
struct Data {
  learning::WindowDataset train, val;
};
const Data& real_data() {
  static const Data d = [] {
    const auto dir = testing::shared_data_dir() / "womd" / "train";
    auto scenes = load_scenario_dir(dir, 5);
    std::vector<Scenario> train(scenes.begin(), scenes.begin() + 3), val(scenes.begin() + 3, scenes.end());
    return Data{learning::WindowDataset(std::move(train), small_window(), 10, 60, 10),
                learning::WindowDataset(std::move(val), small_window(), 10, 60, 25)};
  }();
  return d;
}

SamppTrainConfig tiny_config(const fs::path& out, SamppVariant v = SamppVariant::kPlain) {
  SamppTrainConfig c;
  c.model.variant = v;
  c.model.embed = 8, c.model.hidden = 16, c.model.heads = 2;
  c.train.window = small_window();
  c.train.epochs = 1;
  c.train.batch_size = 4;
  c.train.steps_per_epoch = 3;
  c.train.warmup_steps = 1;
  c.train.seed = 42;
  c.train.out = out;
  return c;
}

bool same_params(SamppNet& a, SamppNet& b) {
  auto pa = a->parameters(), pb = b->parameters();
  if (pa.size() != pb.size()) return false;
  for (std::size_t i = 0; i < pa.size(); ++i)
    if (!torch::equal(pa[i], pb[i])) return false;
  return true;
}

TEST(SamppTrainer, LossFallsOnRealScenes) {
  torch::set_num_threads(1);
  const auto& data = real_data();
  ASSERT_GE(data.train.size(), 8u);
  ASSERT_GT(data.val.size(), 0u);
  for (auto v : {SamppVariant::kPlain, SamppVariant::kPlan}) {
    const auto dir = testing::temp_dir();
    auto c = tiny_config(dir / "m.pt", v);
    c.train.epochs = 5;
    c.train.steps_per_epoch = 4;
    c.train.warmup_steps = 2;
    c.train.lr = 5e-3;
    c.train.augment = learning::AugmentConfig{};  // a clean signal for the check
    const auto r = train_sampp(c, data.train, data.val, nullptr);
    ASSERT_EQ(r.epochs.size(), 5u);
    EXPECT_LT(r.epochs.back().train_loss, 0.8 * r.epochs.front().train_loss) << to_string(v);
    EXPECT_LT(r.epochs.back().val.loss, r.epochs.front().val.loss) << to_string(v);
    EXPECT_GT(r.epochs.back().val.agents, 0);
    EXPECT_TRUE(fs::exists(c.train.out));
    EXPECT_TRUE(fs::exists(learning::checkpoint_path(c.train.out)));
    EXPECT_TRUE(fs::exists(learning::csv_path(c.train.out)));
    auto loaded = load_sampp(c.train.out);  // the best epoch's model, with its record
    EXPECT_EQ(loaded.config.variant, v);
    EXPECT_HAS(loaded.record_json, "\"val_fde_m\"");
    EXPECT_HAS(loaded.record_json, "\"train_seconds\"");
  }
}

TEST(SamppTrainer, PlanVariantHasNoLossOnTheEgo) {
  const auto& data = real_data();
  std::vector<std::size_t> idx = {0, 1};
  const auto batch = data.train.batch(idx);
  SamppConfig plain, plan;
  plan.variant = SamppVariant::kPlan;
  const auto mp = target_mask(plain, batch, 10), mq = target_mask(plan, batch, 10);
  EXPECT_GT(mp.select(1, 0).sum().item<double>(), 0.0);
  EXPECT_EQ(mq.select(1, 0).sum().item<double>(), 0.0);
  EXPECT_TRUE(torch::equal(mp.narrow(1, 1, mp.size(1) - 1), mq.narrow(1, 1, mq.size(1) - 1)));
  // The loss ignores masked pairs whatever their targets.
  auto pred = torch::zeros({1, 2, 3, 2}), target = torch::zeros({1, 2, 3, 5}), mask = torch::ones({1, 2, 3});
  target[0][1].fill_(-10000.0f);
  mask[0][1].zero_();
  EXPECT_EQ(position_loss(pred, target, mask, 1.0).item<float>(), 0.0f);
}

TEST(SamppTrainer, DeterministicForASeed) {
  torch::set_num_threads(1);
  const auto dir = testing::temp_dir();
  const auto& data = real_data();
  auto a = train_sampp(tiny_config(dir / "a.pt"), data.train, data.val, nullptr);
  auto b = train_sampp(tiny_config(dir / "b.pt"), data.train, data.val, nullptr);
  EXPECT_TRUE(same_params(a.net, b.net));
  EXPECT_EQ(a.epochs.back().val.loss, b.epochs.back().val.loss);
  auto other = tiny_config(dir / "c.pt");
  other.train.seed = 43;
  auto c = train_sampp(other, data.train, data.val, nullptr);
  EXPECT_FALSE(same_params(a.net, c.net));
}

TEST(SamppTrainer, ResumedRunEqualsUninterruptedRun) {
  torch::set_num_threads(1);
  const auto dir = testing::temp_dir();
  const auto& data = real_data();
  auto full = tiny_config(dir / "full.pt", SamppVariant::kPlan);
  full.train.epochs = 2;
  auto whole = train_sampp(full, data.train, data.val, nullptr);
  auto part = tiny_config(dir / "part.pt", SamppVariant::kPlan);
  part.train.epochs = 2;
  part.train.stop_after_epoch = 1;
  auto first = train_sampp(part, data.train, data.val, nullptr);
  ASSERT_EQ(first.epochs.size(), 1u);
  auto rest = part;
  rest.train.stop_after_epoch = 0;
  rest.train.resume = learning::checkpoint_path(rest.train.out);
  auto second = train_sampp(rest, data.train, data.val, nullptr);
  ASSERT_EQ(second.epochs.size(), 2u);
  EXPECT_TRUE(same_params(whole.net, second.net));
  // A checkpoint of the other variant is refused, naming the checkpoint.
  auto wrong = rest;
  wrong.model.variant = SamppVariant::kPlain;
  EXPECT_HAS(testing::error_of([&] { train_sampp(wrong, data.train, data.val, nullptr); }), "part.pt.ckpt");
}

TEST(SamppTrainer, RefusesToOverwriteWithoutForce) {
  const auto dir = testing::temp_dir();
  const auto& data = real_data();
  const auto out = testing::write_file(dir / "existing.pt", "precious");
  const auto msg = testing::error_of([&] { train_sampp(tiny_config(out), data.train, data.val, nullptr); });
  EXPECT_HAS(msg, "existing.pt");
  EXPECT_HAS(msg, "--force");
  EXPECT_EQ(testing::read_file(out), "precious");
  auto c = tiny_config(out);
  c.train.force = true;
  train_sampp(c, data.train, data.val, nullptr);
  EXPECT_TRUE(is_sampp_model_file(out));
}

}  // namespace
}  // namespace imapsim::sampp
