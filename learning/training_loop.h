#pragma once
// The training loop every model family shares (agents/imap's train_imap and agents/sampp's
// train_sampp run through it): Adam with linear warm-up, cosine decay and gradient-norm
// clipping; data-parallel slices (ProcessGroup); a validation pass per epoch; the best model
// kept at `out`, a resumable checkpoint at `out`.ckpt and a CSV log at `out`.csv. The model, its
// loss, its evaluation and its file format come in through TrainHooks.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "learning/dataset.h"
#include "learning/prediction_metrics.h"

namespace imapsim::learning {

class ProcessGroup;  // learning/distributed.h

struct TrainLoopConfig {
  WindowConfig window;
  AugmentConfig augment = AugmentConfig::paper(false);
  int epochs = 10;
  int batch_size = 32;
  int steps_per_epoch = 0;   // 0: every training window once per epoch
  double lr = 2e-3;          // DESIGN: 2e-3 with warm-up + cosine worked, 5e-4 was too slow
  int warmup_steps = 100;
  double final_lr_ratio = 0.05;
  double clip_norm = 1.0;
  // Settings of the shared losses (losses.h), read by each family's loss hook.
  double huber_delta = 1.0;  // metres for positions, radians for heading
  double heading_weight = 1.0;
  // Reaction training (DESIGN section 4, issue 11; the forcing itself is drawn by the dataset,
  // AugmentConfig::force_probability). Weight of agents moving at t0 (> 1 m/s) in the imitation
  // loss, parked ones 1 (62% of window agents are parked); weight of the soft overlap penalty
  // between rollout vehicles (collision_loss); selection of the kept epoch on moving vehicles'
  // val FDE instead of all agents'.
  double moving_weight = 1.0;
  // Weight (on top of moving_weight) of the counterfactual followers' targets
  // (SceneTensors::reacting): one or two agents of a window among ~16 are the ones that show how
  // to brake behind a braking leader. 1: weighted as any agent.
  double follower_weight = 1.0;
  double collision_weight = 0.0;
  // Weight of the time-headway penalty (headway_loss): a follower closer to the vehicle ahead in
  // its lane than headway_gap_m + speed * headway_time_s, IDM's desired gap. 0: off.
  double headway_weight = 0.0;
  double headway_time_s = 0.5;
  double headway_gap_m = 1.0;
  // Weight of the road-edge penalty (offroad_loss): a rolled-out vehicle within offroad_margin_m
  // of a road edge or across it. 0: off.
  double offroad_weight = 0.0;
  double offroad_margin_m = 0.3;
  bool select_on_moving = false;
  // Windows holding a vehicle at least fast_window_speed_mps fast at t0 appear this many times
  // per epoch (1: once, as every window). Fast following is rare in WOMD train (a follower above
  // 25 m/s in 0.5% of windows) and is where the policy still rear-ends (issue 11).
  int fast_window_repeats = 1;
  double fast_window_speed_mps = 20.0;
  std::uint64_t seed = 0;
  int threads = 1;           // torch intra-op threads (DESIGN: one was fastest)
  std::filesystem::path out;                   // best model; also out.ckpt and out.csv
  std::optional<std::filesystem::path> resume; // a checkpoint written by an earlier run
  bool force = false;        // allow overwriting an existing model at `out`
  int stop_after_epoch = 0;  // > 0: return after this epoch (schedule still spans `epochs`)
  bool progress = false;     // draw a progress bar with ETA on stderr
  std::string record_json = "{}";  // extra fields for the model's training record
  // Data parallelism (issue 17). Each optimiser step's batch (batch_size windows, the global
  // batch) is split into `grad_shards` contiguous slices of near-equal size, and the step's
  // gradient is the mean of the slices' loss gradients, the average DDP takes. With `group`
  // (its world size replaces grad_shards) each rank computes one slice and the gradients are
  // all-reduced; rank 0 alone validates and writes the model, checkpoint and CSV. One process
  // with grad_shards = N computes exactly what N ranks compute. Slices after the first draw
  // their augmentation from their own streams, so N = 1 is the single-process training as it was.
  int grad_shards = 1;
  ProcessGroup* group = nullptr;
};

struct EpochRecord {
  int epoch = 0;
  long step = 0;
  double train_loss = 0.0;
  double lr = 0.0;
  double seconds = 0.0;
  double windows_per_s = 0.0;  // training windows per second over all ranks (the validation excluded)
  EvalStats val;
};

// The model is reached only through these hooks: the data order, augmentation, learning-rate
// schedule, clipping, validation, best model, checkpoint, CSV log, progress bar and resume are
// this one code path for every family.
struct TrainHooks {
  torch::nn::Module* module = nullptr;  // parameters to optimise and checkpoint (built and seeded)
  std::function<torch::Tensor(const SceneTensors& batch)> loss;  // training loss of one batch
  std::function<EvalStats(const WindowDataset& val, int batch_size)> evaluate;
  std::function<void(const std::filesystem::path& out, const std::string& record_json)> save_model;
  std::string header_json = "{}";  // describes the model inside checkpoints
  // Throws Error (naming `where`) when a checkpoint's header does not fit this model.
  std::function<void(const std::string& header_json, const std::string& where)> check_resume;
};

struct TrainHistory {
  std::vector<EpochRecord> epochs;
  int best_epoch = -1;
};

// The checks a trainer makes before building anything (output guard, empty data, sizes).
// The windows of one epoch before shuffling: every window once, plus fast_window_repeats - 1
// more copies of each window with a fast vehicle.
std::vector<std::size_t> epoch_windows(const TrainLoopConfig& c, const WindowDataset& train);

void check_train_inputs(const TrainLoopConfig& config, const WindowDataset& train, const WindowDataset& val);
// Runs (or resumes) the loop; config.augment is used as given. Deterministic for a seed and
// thread count when the module was built right after torch::manual_seed(config.seed).
TrainHistory run_training(const TrainLoopConfig& config, const TrainHooks& hooks, const WindowDataset& train,
                          const WindowDataset& val, std::ostream* log);

// Paths of the side files written next to the model.
std::filesystem::path checkpoint_path(const std::filesystem::path& out);
std::filesystem::path csv_path(const std::filesystem::path& out);

}  // namespace imapsim::learning
