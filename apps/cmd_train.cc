// `imapsim train`: model-based imitation learning of the IMAP policy (agents/imap/trainer.h),
// or the SAMPP* / SAMPP*(plan) baselines (agents/sampp/sampp_trainer.h) through the same loop
// (learning/training_loop.h).
#include <unistd.h>

#include <iostream>
#include <iterator>
#include <limits>
#include <optional>
#include <nlohmann/json.hpp>

#include "learning/distributed.h"
#include "env/io/scenario_dir.h"
#include "agents/imap/trainer.h"
#include "agents/sampp/sampp_trainer.h"
#include "apps/commands.h"
#include "apps/distributed_options.h"
#include "env/core/error.h"

namespace imapsim::apps {

namespace {
struct TrainOptions {
  std::string model = "imap";
  std::string variant = "map";
  std::vector<std::string> data;  // several folders are read one after the other (WOMD + NGSIM)
  std::string val, out, resume, init;
  std::uint64_t seed = 0;
  int epochs = 10;
  int batch_size = 32;
  int steps_per_epoch = 0;
  int threads = 1;
  double lr = 2e-3;
  int max_agents = 16;
  int max_polylines = 96;
  int horizon = 30;
  int max_files = 0;
  int val_stride = 10;
  bool force = false;
  bool no_augment = false;
  // The architecture and its training recipe; each knob below overrides the recipe's value.
  std::string arch = "local";
  std::optional<double> force_prob, brake_prob, moving_weight, collision_weight;
  double brake_speed_exponent = 0.0;
  double synthetic_followers = 0.0, synthetic_min_speed = 15.0;
  int fast_window_repeats = 1;
  double fast_window_speed = 20.0;
  double headway_weight = 0.0, headway_time = 0.5, headway_gap = 1.0;
  bool brake_followers = false;
  double follower_weight = 1.0;
  std::string follower_target = "idm";
  double offroad_weight = 0.0, offroad_margin = 0.3;
  std::optional<std::string> select_on, map_selection;
  std::optional<int> t0_max;
  DistributedOptions dist;  // data parallelism
  int grad_shards = 1;
};

// The recipe of each architecture (issue 11). "paper": the paper's letter, as the first shipped
// models were trained. "local": the local architecture with reaction training: forcing in half
// the windows, a braking leader in 30% of those, moving agents weighted 3x, the overlap
// penalty, per-agent map segments, windows up to the end of the 20 s scenes, epochs selected on
// moving vehicles' FDE.
struct Recipe {
  double force_prob, brake_prob, moving_weight, collision_weight;
  std::string select_on, map_selection;
  int t0_max;  // -1: every start step the scene allows
};
Recipe recipe_of(const std::string& arch) {
  if (arch == "paper") return {0.0, 0.0, 1.0, 0.0, "fde", "centre", 60};
  return {0.5, 0.3, 3.0, 5.0, "fde_moving", "agents", -1};
}
}  // namespace

Handler register_train(CLI::App& sub) {
  auto o = std::make_shared<TrainOptions>();
  sub.add_option("--model", o->model, "Model family: imap, sampp (SAMPP*), sampp_plan (SAMPP*(plan))")
      ->check(CLI::IsMember({"imap", "sampp", "sampp_plan"}));
  sub.add_option("--variant", o->variant, "IMAP variant: no_interact, interact, map, map_nlls (--model imap only)")
      ->check(CLI::IsMember({"no_interact", "interact", "map", "map_nlls"}));
  sub.add_option("--data", o->data, "Folder of training scenarios, any format the loaders read; repeat to add folders")
      ->required();
  sub.add_option("--val", o->val, "Directory of validation scenarios")->required();
  sub.add_option("--out", o->out, "Model file to write (best epoch); also OUT.ckpt and OUT.csv")->required();
  sub.add_option("--seed", o->seed, "Seed of initialisation, data order and augmentation");
  sub.add_option("--epochs", o->epochs, "Epochs (learning-rate schedule spans all of them)")->check(CLI::PositiveNumber);
  sub.add_option("--resume", o->resume, "Continue from a checkpoint (OUT.ckpt of an earlier run)");
  sub.add_option("--init", o->init, "Fine-tune: start from this model's weights with a new optimiser and schedule (imap)")
      ->check(CLI::ExistingFile);
  sub.add_option("--batch-size", o->batch_size, "Windows per optimiser step")->check(CLI::PositiveNumber);
  sub.add_option("--steps-per-epoch", o->steps_per_epoch, "Limit optimiser steps per epoch (0: all windows)");
  sub.add_option("--threads", o->threads, "Torch threads (1 was fastest for these small ops)")->check(CLI::PositiveNumber);
  sub.add_option("--lr", o->lr, "Peak learning rate (warm-up, cosine decay)");
  sub.add_option("--max-agents", o->max_agents, "Agents per window (ego + nearest)")->check(CLI::PositiveNumber);
  sub.add_option("--max-polylines", o->max_polylines, "Map segments per window")->check(CLI::PositiveNumber);
  sub.add_option("--horizon", o->horizon, "Rollout steps of the imitation loss (default 30: 3 s; 0.1 s each)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--max-files", o->max_files, "Read at most this many files per directory (0: all)");
  sub.add_option("--val-stride", o->val_stride, "Validation start steps 10, 10+S, ... <= 60")->check(CLI::PositiveNumber);
  sub.add_flag("--force", o->force, "Overwrite an existing model file");
  sub.add_flag("--no-augment", o->no_augment, "Disable the paper's augmentation");
  sub.add_option("--arch", o->arch, "IMAP architecture and recipe: local (default) or paper (the paper's letter)")
      ->check(CLI::IsMember({"local", "paper"}));
  sub.add_option("--force-prob", o->force_prob, "Windows with teacher-forced agents (local: 0.5, paper: 0)")
      ->check(CLI::Range(0.0, 1.0));
  sub.add_option("--brake-prob", o->brake_prob, "Forced windows whose leader brakes (local: 0.3)")->check(CLI::Range(0.0, 1.0));
  sub.add_option("--brake-speed-exponent", o->brake_speed_exponent,
                 "Braking leader drawn with weight speed^k among its candidates (default 0: uniformly)")
      ->check(CLI::NonNegativeNumber);
  sub.add_flag("--brake-followers", o->brake_followers,
               "Braking leader: give the cars behind it an IDM-braked counterfactual target instead of none");
  sub.add_option("--follower-target", o->follower_target,
                 "Counterfactual followers' target: idm (the lower of the logged and the IDM speed behind the braked "
                 "leader; default) or reaction (the logged speed less IDM's reaction to how the braked leader differs "
                 "from its log)")
      ->check(CLI::IsMember({"idm", "reaction"}));
  sub.add_option("--follower-weight", o->follower_weight,
                 "Loss weight of the counterfactual followers' braked targets, on top of --moving-weight (default 1)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--synthetic-followers", o->synthetic_followers,
                 "Braking leader without a follower, at least --synthetic-min-speed fast: give it a synthetic IDM-braked "
                 "follower (a copy of its motion 0.3-1.2 s behind it) with this probability (default 0: off)")
      ->check(CLI::Range(0.0, 1.0));
  sub.add_option("--synthetic-min-speed", o->synthetic_min_speed,
                 "Slowest leader that gets a synthetic follower, m/s (default 15)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--fast-window-repeats", o->fast_window_repeats,
                 "Windows with a vehicle at least --fast-window-speed fast appear this many times per epoch (default 1)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--fast-window-speed", o->fast_window_speed, "Speed that makes a window fast, m/s (default 20)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--moving-weight", o->moving_weight, "Loss weight of agents moving at t0 (local: 3)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--collision-weight", o->collision_weight, "Weight of the overlap penalty (local: 5)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--headway-weight", o->headway_weight,
                 "Weight of the time-headway penalty: a follower inside gap + speed x time of the car ahead (default 0: off)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--headway-time", o->headway_time, "Desired time headway of that penalty in s (default 0.5)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--headway-gap", o->headway_gap, "Desired standstill gap of that penalty in m (default 1)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--offroad-weight", o->offroad_weight,
                 "Weight of the road-edge penalty: a rolled-out vehicle within the margin of a road edge or across it (default 0: off)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--offroad-margin", o->offroad_margin, "Margin of that penalty in m (default 0.3)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--select-on", o->select_on, "Kept epoch: lowest val fde (all agents) or fde_moving (local)")
      ->check(CLI::IsMember({"fde", "fde_moving"}));
  sub.add_option("--map-selection", o->map_selection, "Map segments near the centre or near every agent (local: agents)")
      ->check(CLI::IsMember({"centre", "agents"}));
  sub.add_option("--t0-max", o->t0_max, "Last training start step (-1: up to the end of each scene; local: -1, paper: 60)");
  add_distributed_options(&sub, o->dist);
  sub.add_option("--grad-shards", o->grad_shards,
                 "One process computing each step's gradient as N ranks would (a check of data-parallel runs)")
      ->check(CLI::PositiveNumber);
  return [o]() -> int {
    const bool is_sampp = o->model != "imap";
    bool nlls = false;
    const auto variant = imap::parse_variant(o->variant, &nlls);
    if (!variant) IMAPSIM_FAIL("--variant '", o->variant, "' is unknown");
    imap::TrainConfig c;
    c.model.variant = *variant;
    c.nlls = is_sampp ? false : nlls;
    c.augment = o->no_augment ? learning::AugmentConfig{} : learning::AugmentConfig::paper(c.nlls);
    c.window.max_agents = o->max_agents;
    c.window.max_polylines = o->max_polylines;
    c.window.horizon = o->horizon;
    const Recipe r = recipe_of(o->arch);
    c.model.local = o->arch == "local" && !is_sampp;
    c.augment.force_probability = is_sampp ? 0.0 : o->force_prob.value_or(r.force_prob);
    c.augment.brake_probability = o->brake_prob.value_or(r.brake_prob);
    c.augment.brake_followers = o->brake_followers;
    c.augment.brake_speed_exponent = o->brake_speed_exponent;
    c.augment.follower_reacts_to_change = o->follower_target == "reaction";
    c.augment.synthetic_follower_probability = o->synthetic_followers;
    c.augment.synthetic_follower_min_speed_mps = o->synthetic_min_speed;
    c.fast_window_repeats = o->fast_window_repeats;
    c.fast_window_speed_mps = o->fast_window_speed;
    c.moving_weight = o->moving_weight.value_or(r.moving_weight);
    c.follower_weight = o->follower_weight;
    c.collision_weight = is_sampp ? 0.0 : o->collision_weight.value_or(r.collision_weight);
    c.headway_weight = is_sampp ? 0.0 : o->headway_weight;
    c.headway_time_s = o->headway_time, c.headway_gap_m = o->headway_gap;
    c.offroad_weight = is_sampp ? 0.0 : o->offroad_weight;
    c.offroad_margin_m = o->offroad_margin;
    c.select_on_moving = o->select_on.value_or(r.select_on) == "fde_moving";
    c.window.map_selection = *learning::parse_map_selection(o->map_selection.value_or(r.map_selection));
    const int t0_max = o->t0_max.value_or(r.t0_max) < 0 ? std::numeric_limits<int>::max() : o->t0_max.value_or(r.t0_max);
    c.epochs = o->epochs, c.batch_size = o->batch_size, c.steps_per_epoch = o->steps_per_epoch;
    c.threads = o->threads, c.lr = o->lr, c.seed = o->seed, c.force = o->force;
    c.out = o->out;
    if (!o->resume.empty()) c.resume = o->resume;
    if (!o->init.empty()) {
      if (is_sampp) IMAPSIM_FAIL("--init is for --model imap");
      c.init = o->init;
    }
    c.progress = isatty(STDERR_FILENO) != 0;
    // Checked before reading any data, so a refusal is immediate.
    if (!c.resume && !c.force && std::filesystem::exists(c.out))
      IMAPSIM_FAIL(c.out.string(), ": model file already exists; pass --force to overwrite it or --resume to continue");
    // "val_data", not "val": the trainer writes the best epoch's validation metrics as "val".
    const nlohmann::json data_json =
        o->data.size() == 1 ? nlohmann::json(o->data.front()) : nlohmann::json(o->data);
    nlohmann::json record = {{"data", data_json}, {"val_data", o->val}, {"model", o->model},
                             {"variant", is_sampp ? o->model : o->variant}, {"epochs", o->epochs},
                             {"batch_size", o->batch_size}, {"lr", o->lr}, {"threads", o->threads},
                             {"augment", !o->no_augment}, {"arch", o->arch},
                             {"force_probability", c.augment.force_probability},
                             {"brake_probability", c.augment.brake_probability},
                             {"brake_followers", c.augment.brake_followers},
                             {"brake_speed_exponent", c.augment.brake_speed_exponent},
                             {"synthetic_follower_probability", c.augment.synthetic_follower_probability},
                             {"synthetic_follower_min_speed_mps", c.augment.synthetic_follower_min_speed_mps},
                             {"fast_window_repeats", c.fast_window_repeats},
                             {"fast_window_speed_mps", c.fast_window_speed_mps},
                             {"moving_weight", c.moving_weight},
                             {"follower_weight", c.follower_weight},
                             {"follower_target", o->follower_target},
                             {"collision_weight", c.collision_weight},
                             {"headway_weight", c.headway_weight}, {"headway_time_s", c.headway_time_s},
                             {"headway_gap_m", c.headway_gap_m},
                             {"offroad_weight", c.offroad_weight}, {"offroad_margin_m", c.offroad_margin_m},
                             {"select_on", c.select_on_moving ? "fde_moving" : "fde"},
                             {"map_selection", std::string(learning::to_string(c.window.map_selection))},
                             {"t0_max", o->t0_max.value_or(r.t0_max)}};
    const learning::DistributedConfig dist = o->dist.config();
    if (dist.enabled() && o->grad_shards != 1) IMAPSIM_FAIL("--grad-shards is for one process; with --world-size the ranks are the shards");
    c.grad_shards = o->grad_shards;
    if (dist.enabled()) record["world_size"] = dist.world_size;
    if (o->grad_shards > 1) record["grad_shards"] = o->grad_shards;
    c.record_json = record.dump();
    // Joined before the data is read, so that a wrong setting fails at once; the settings
    // (everything but the rank) must agree between ranks.
    std::unique_ptr<learning::ProcessGroup> group;
    if (dist.enabled()) {
      nlohmann::json fingerprint = record;
      fingerprint["seed"] = o->seed, fingerprint["steps_per_epoch"] = o->steps_per_epoch, fingerprint["resume"] = o->resume;
      fingerprint["max_agents"] = o->max_agents, fingerprint["max_polylines"] = o->max_polylines;
      fingerprint["max_files"] = o->max_files, fingerprint["val_stride"] = o->val_stride;
      group = std::make_unique<learning::ProcessGroup>(dist, fingerprint.dump());
      c.group = group.get();
      if (dist.rank != 0) c.progress = false;
    }
    std::vector<Scenario> train_scenes;
    for (const auto& dir : o->data) {
      std::cerr << "reading " << dir << "\n";
      auto scenes = load_scenario_dir(dir, o->max_files);
      std::move(scenes.begin(), scenes.end(), std::back_inserter(train_scenes));
    }
    std::cerr << "reading " << o->val << "\n";
    learning::WindowDataset train(std::move(train_scenes), c.window, 10, t0_max, 1);
    learning::WindowDataset val(load_scenario_dir(o->val, o->max_files), c.window, 10, 60, o->val_stride);
    std::cerr << "train: " << train.size() << " windows from " << train.num_scenes() << " scenes; val: "
              << val.size() << " windows from " << val.num_scenes() << " scenes\n";
    std::vector<learning::EpochRecord> epochs;
    int best_epoch = -1;
    if (!is_sampp) {
      auto result = imap::train_imap(c, train, val, &std::cout);
      epochs = std::move(result.epochs), best_epoch = result.best_epoch;
    } else {
      sampp::SamppTrainConfig sc;
      sc.model.variant = *sampp::parse_sampp_variant(o->model);
      sc.model.history_steps = c.window.history_steps, sc.model.horizon = c.window.horizon;
      sc.train = c;
      auto result = sampp::train_sampp(sc, train, val, &std::cout);
      epochs = std::move(result.epochs), best_epoch = result.best_epoch;
    }
    if (best_epoch > 0 && (!group || group->rank() == 0)) {
      const auto& b = epochs.at(best_epoch - 1 - (epochs.front().epoch - 1));
      std::cout << "best epoch " << b.epoch << ": val ADE " << b.val.ade_m << " m, FDE " << b.val.fde_m
                << " m -> " << c.out.string() << "\n";
    }
    return 0;
  };
}

}  // namespace imapsim::apps
