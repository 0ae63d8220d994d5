#include "agents/imap/trainer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "agents/imap/model_io.h"
#include "env/core/error.h"
#include "tests/support/test_data.h"
#include "tests/support/tiny_scenes.h"

namespace imapsim::imap {
using namespace learning;  // the window, tensor and loss helpers the IMAP code is built on
namespace {

namespace fs = std::filesystem;
using testing::tiny_scene;

WindowConfig tiny_window() { return testing::tiny_window(6, 10); }

struct Data {
  WindowDataset train, val;
};

Data tiny_data() {
  return {WindowDataset(testing::tiny_scenes(3), tiny_window(), 10, 60, 5),
          WindowDataset(testing::tiny_scenes(2), tiny_window(), 10, 10)};
}

TrainConfig tiny_config(const fs::path& out, Variant v = Variant::kInteract) {
  TrainConfig c;
  c.model.variant = v;
  c.window = tiny_window();
  c.epochs = 1;
  c.batch_size = 4;
  c.steps_per_epoch = 3;
  c.warmup_steps = 1;
  c.seed = 42;
  c.out = out;
  return c;
}

std::vector<torch::Tensor> params_of(ImapNet& net) {
  std::vector<torch::Tensor> out;
  for (const auto& p : net->parameters()) out.push_back(p.detach().clone());
  return out;
}

bool same_params(ImapNet& a, ImapNet& b) {
  auto pa = params_of(a), pb = params_of(b);
  if (pa.size() != pb.size()) return false;
  for (std::size_t i = 0; i < pa.size(); ++i)
    if (!torch::equal(pa[i], pb[i])) return false;
  return true;
}

TEST(Trainer, LossFallsOnATinyProblem) {
  const auto dir = imapsim::testing::temp_dir();
  const auto data = tiny_data();
  auto c = tiny_config(dir / "m.pt", Variant::kMap);
  c.epochs = 6;
  c.steps_per_epoch = 4;
  c.warmup_steps = 2;
  c.lr = 3e-3;
  c.augment = AugmentConfig{};  // no augmentation: a clean signal for the check
  const auto r = train_imap(c, data.train, data.val, nullptr);
  ASSERT_EQ(r.epochs.size(), 6u);
  EXPECT_LT(r.epochs.back().train_loss, 0.7 * r.epochs.front().train_loss);
  EXPECT_LT(r.epochs.back().val.loss, r.epochs.front().val.loss);
  EXPECT_GT(r.epochs.back().val.agents, 0);
  EXPECT_TRUE(fs::exists(c.out));
  EXPECT_TRUE(fs::exists(checkpoint_path(c.out)));
  // CSV: a header and one row per epoch.
  std::ifstream csv(csv_path(c.out));
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 7);
}

TEST(Trainer, DeterministicForASeed) {
  const auto dir = imapsim::testing::temp_dir();
  const auto data = tiny_data();
  auto a = train_imap(tiny_config(dir / "a.pt"), data.train, data.val, nullptr);
  auto b = train_imap(tiny_config(dir / "b.pt"), data.train, data.val, nullptr);
  EXPECT_TRUE(same_params(a.net, b.net));
  auto other = tiny_config(dir / "c.pt");
  other.seed = 43;
  auto c = train_imap(other, data.train, data.val, nullptr);
  EXPECT_FALSE(same_params(a.net, c.net));
}

TEST(Trainer, InitStartsFromAModelsWeights) {
  const auto dir = imapsim::testing::temp_dir();
  const auto data = tiny_data();
  auto a = train_imap(tiny_config(dir / "a.pt"), data.train, data.val, nullptr);
  // With a vanishing learning rate the fine-tune ends where it started: at a's weights, not at
  // its own seed's initialisation.
  auto tuned = tiny_config(dir / "tuned.pt");
  tuned.seed = 7, tuned.lr = 1e-12, tuned.init = dir / "a.pt";
  auto b = train_imap(tuned, data.train, data.val, nullptr);
  auto fresh = tuned;
  fresh.out = dir / "fresh.pt", fresh.init.reset();
  auto c = train_imap(fresh, data.train, data.val, nullptr);
  const auto pa = params_of(a.net), pb = params_of(b.net), pc = params_of(c.net);
  double tuned_gap = 0.0, fresh_gap = 0.0;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    tuned_gap = std::max(tuned_gap, (pa[i] - pb[i]).abs().max().item<double>());
    fresh_gap = std::max(fresh_gap, (pa[i] - pc[i]).abs().max().item<double>());
  }
  EXPECT_LT(tuned_gap, 1e-6);
  EXPECT_GT(fresh_gap, 1e-3);
  // Another variant's model, or --init with --resume, is refused.
  auto wrong = tiny_config(dir / "wrong.pt", Variant::kMap);
  wrong.init = dir / "a.pt";
  EXPECT_THROW(train_imap(wrong, data.train, data.val, nullptr), Error);
  auto both = tuned;
  both.out = dir / "both.pt", both.resume = checkpoint_path(dir / "a.pt");
  EXPECT_THROW(train_imap(both, data.train, data.val, nullptr), Error);
}

TEST(Trainer, RefusesToOverwriteWithoutForce) {
  const auto dir = imapsim::testing::temp_dir();
  const auto data = tiny_data();
  const auto out = imapsim::testing::write_file(dir / "existing.pt", "precious");
  try {
    train_imap(tiny_config(out), data.train, data.val, nullptr);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("existing.pt"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos);
  }
  EXPECT_EQ(imapsim::testing::read_file(out), "precious");
  auto c = tiny_config(out);
  c.force = true;
  train_imap(c, data.train, data.val, nullptr);
  EXPECT_NE(imapsim::testing::read_file(out), "precious");
}

TEST(Trainer, ResumedRunEqualsUninterruptedRun) {
  const auto dir = imapsim::testing::temp_dir();
  const auto data = tiny_data();
  auto full = tiny_config(dir / "full.pt");
  full.epochs = 2;
  auto whole = train_imap(full, data.train, data.val, nullptr);
  auto part = tiny_config(dir / "part.pt");
  part.epochs = 2;
  part.stop_after_epoch = 1;  // interrupted after epoch 1
  auto first = train_imap(part, data.train, data.val, nullptr);
  ASSERT_EQ(first.epochs.size(), 1u);
  EXPECT_FALSE(same_params(whole.net, first.net));
  auto rest = tiny_config(dir / "part.pt");
  rest.epochs = 2;
  rest.resume = checkpoint_path(rest.out);
  auto second = train_imap(rest, data.train, data.val, nullptr);
  ASSERT_EQ(second.epochs.size(), 2u);
  EXPECT_EQ(second.epochs[1].epoch, 2);
  EXPECT_TRUE(same_params(whole.net, second.net));
  EXPECT_EQ(second.epochs[1].val.loss, whole.epochs[1].val.loss);
  // A checkpoint of another variant is refused.
  auto wrong = rest;
  wrong.model.variant = Variant::kMap;
  EXPECT_THROW(train_imap(wrong, data.train, data.val, nullptr), Error);
}

TEST(Trainer, LocalReactionRecipeTrainsAndLogsMapAttention) {
  const fs::path out = fs::temp_directory_path() / "imapsim_reaction_training" / "m.pt";
  fs::remove_all(out.parent_path());
  WindowConfig w;
  w.max_agents = 4, w.max_polylines = 8, w.points_per_segment = 5, w.horizon = 20;
  w.map_selection = MapSelection::kAgents;
  std::vector<Scenario> scenes;
  for (double off : {0.0, 100.0, 200.0}) {
    Scenario sc = tiny_scene({{0, 0, 0, 12}, {15, 0, 0, 10}, {5, 3.5, 0, 8}}, 91, off);
    Polyline lane;
    lane.type = RoadType::kLane;
    for (int k = 0; k <= 400; ++k) lane.points_m.push_back({off - 10.0 + k * 0.5, 0.0});
    sc.road_graph = RoadGraph({lane});
    scenes.push_back(std::move(sc));
  }
  WindowDataset train(scenes, w, 10, 60, 5), val(scenes, w, 10, 10);
  TrainConfig c;
  c.model.variant = Variant::kMap;
  c.model.local = true;
  c.window = w;
  c.augment.force_probability = 1.0, c.augment.brake_probability = 0.5;
  c.moving_weight = 3.0, c.collision_weight = 5.0, c.select_on_moving = true;
  c.epochs = 2, c.batch_size = 4, c.steps_per_epoch = 3, c.warmup_steps = 1, c.seed = 9;
  c.out = out;
  const TrainResult r = train_imap(c, train, val, nullptr);
  ASSERT_EQ(r.epochs.size(), 2u);
  for (const auto& e : r.epochs) {
    EXPECT_TRUE(std::isfinite(e.train_loss));
    EXPECT_GT(e.val.map_uniform_entropy, 0.0);  // logged per epoch
    EXPECT_LE(e.val.map_entropy, e.val.map_uniform_entropy + 1e-9);
  }
  // The kept epoch is the one with the lowest moving-vehicle FDE.
  const int best = r.epochs[0].val.fde_moving_m <= r.epochs[1].val.fde_moving_m ? 1 : 2;
  EXPECT_EQ(r.best_epoch, best);
  fs::remove_all(out.parent_path());
}

// follower_weight weighs the counterfactual followers' braked targets and nothing else: without
// brake_followers (no follower targets) it leaves the run bit for bit as it was; with them the
// loss changes.
TEST(Trainer, FollowerWeightActsOnlyOnCounterfactualFollowers) {
  const fs::path out = testing::temp_dir() / "follower_weight" / "m.pt";
  std::vector<Scenario> scenes;
  for (double off : {0.0, 100.0}) scenes.push_back(tiny_scene({{0, 0, 0, 12}, {12, 0, 0, 12}, {-14, 0, 0, 12}}, 91, off));
  WindowDataset train(scenes, tiny_window(), 10, 40, 5), val(scenes, tiny_window(), 10, 10);
  auto loss_of = [&](bool followers, double weight) {
    fs::remove_all(out.parent_path());
    TrainConfig c = tiny_config(out);
    c.augment.force_probability = 1.0, c.augment.force_agent_probability = 1.0, c.augment.force_ego_probability = 0.0;
    c.augment.brake_probability = 1.0, c.augment.brake_followers = followers;
    c.moving_weight = 3.0, c.follower_weight = weight;
    return train_imap(c, train, val, nullptr).epochs.at(0).train_loss;
  };
  EXPECT_EQ(loss_of(false, 4.0), loss_of(false, 1.0));
  EXPECT_NE(loss_of(true, 4.0), loss_of(true, 1.0));
  fs::remove_all(out.parent_path());
}

}  // namespace
}  // namespace imapsim::imap
