#pragma once
// Model-based imitation learning of the IMAP policy (paper section 3.1, appendix C): BPTT
// through the differentiable unicycle over a teacher-forced history and a closed-loop rollout,
// Huber loss on positions and heading (no speed loss), masked by validity; Adam with linear
// warm-up, cosine decay and gradient-norm clipping; a validation pass per epoch; the best model
// kept at `out`, a resumable checkpoint at `out`.ckpt and a CSV log at `out`.csv.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "agents/imap/dataset.h"
#include "agents/imap/imap_model.h"

namespace imapsim::imap {

class ProcessGroup;  // agents/imap/distributed.h

struct TrainConfig {
  ImapConfig model;          // variant and sizes of the network
  bool nlls = false;         // map_nlls: NLLS-perturbed windows during training
  WindowConfig window;
  AugmentConfig augment = AugmentConfig::paper(false);
  int epochs = 10;
  int batch_size = 32;
  int steps_per_epoch = 0;   // 0: every training window once per epoch
  double lr = 2e-3;          // DESIGN: 2e-3 with warm-up + cosine worked, 5e-4 was too slow
  int warmup_steps = 100;
  double final_lr_ratio = 0.05;
  double clip_norm = 1.0;
  double huber_delta = 1.0;  // metres for positions, radians for heading
  double heading_weight = 1.0;
  // Reaction training (DESIGN section 4, issue 11; the forcing itself is drawn by the dataset,
  // AugmentConfig::force_probability). Weight of agents moving at t0 (> 1 m/s) in the imitation
  // loss, parked ones 1 (62% of window agents are parked); weight of the soft overlap penalty
  // between rollout vehicles (collision_loss); selection of the kept epoch on moving vehicles'
  // val FDE instead of all agents'.
  double moving_weight = 1.0;
  double collision_weight = 0.0;
  // Weight of the time-headway penalty (headway_loss): a follower closer to the vehicle ahead in
  // its lane than headway_gap_m + speed * headway_time_s, IDM's desired gap. 0: off.
  double headway_weight = 0.0;
  double headway_time_s = 0.5;
  double headway_gap_m = 1.0;
  bool select_on_moving = false;
  std::uint64_t seed = 0;
  int threads = 1;           // torch intra-op threads (DESIGN: one was fastest)
  std::filesystem::path out;                   // best model; also out.ckpt and out.csv
  std::optional<std::filesystem::path> resume; // a checkpoint written by an earlier run
  // Fine-tuning: start from this model file's parameters (same variant and architecture) with a
  // new optimiser and schedule. The IMAP path only.
  std::optional<std::filesystem::path> init;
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

// Prediction quality on windows: ADE/FDE over the rollout horizon.
struct EvalStats {
  double loss = 0.0;
  double ade_m = 0.0, fde_m = 0.0;                // agents present at t0 and valid at the last step
  long agents = 0;
  double ade_moving_m = 0.0, fde_moving_m = 0.0;  // vehicles valid over the whole window, > 1 m/s at t0
  double cv_ade_moving_m = 0.0, cv_fde_moving_m = 0.0;  // constant speed and heading, same agents
  long moving = 0;
  // Rolled-out vehicles that overlap another vehicle at some step (pairs overlapping in the log
  // at t0 excepted), over vehicles present at t0: the IMAP evaluation only (0 elsewhere).
  double collision_rate = 0.0;
  // Local MapAttention on moving vehicles, means over agent-steps (AttentionStats); 0 when the
  // model has none.
  double map_entropy = 0.0, map_uniform_entropy = 0.0, map_top_weight = 0.0, map_top_within_2m = 0.0;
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

struct TrainResult {
  std::vector<EpochRecord> epochs;
  int best_epoch = -1;
  ImapNet net{nullptr};  // parameters after the last epoch
};

// Masked imitation loss: mean over valid (agent, step) of Huber(dx) + Huber(dy) +
// heading_weight * Huber(wrapped heading error). pred/target [B, A, H, 5], valid [B, A, H].
torch::Tensor imitation_loss(const torch::Tensor& pred, const torch::Tensor& target,
                             const torch::Tensor& valid, double huber_delta, double heading_weight);

// Imitation loss with a per-agent weight [B, A] (the moving-agent weighting): sum of weight *
// per-sample loss over valid samples, divided by the sum of the weights of the valid samples.
torch::Tensor weighted_imitation_loss(const torch::Tensor& pred, const torch::Tensor& target,
                                      const torch::Tensor& valid, const torch::Tensor& agent_weight,
                                      double huber_delta, double heading_weight);

// Soft overlap penalty of rolled-out vehicles (pedestrians excepted): each vehicle is three
// circles of radius 0.4 width along its length; the penalty is the squared overlap depth of
// every circle pair of two different agents, summed over pairs and steps and divided by the
// number of present agent-steps. Pairs already overlapping in the log at t0 (annotation noise,
// parked rows) and pairs of two forced agents are left out. states [B, A, H, 5], attr
// [B, A, kAgentAttrDim], present [B, A], forced [B, A] or undefined, start [B, A, 5] (t0).
torch::Tensor collision_loss(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& present,
                             const torch::Tensor& forced, const torch::Tensor& start);

// Time-headway penalty on a rollout: for every ordered pair (follower i, leader j) of present
// non-pedestrians, at every step, with j ahead of i in i's frame (longitudinal offset > 0) and
// laterally overlapping it (|lateral offset| < (w_i + w_j) / 2, fading linearly over one more
// metre), the bumper gap g = lon - (l_i + l_j) / 2 and the desired gap d = gap_m + v_i * time_s
// give the violation relu(d - g), costed by a Huber of 1 m. The leader's state is detached: keeping the distance is the follower's
// job. Pairs below the desired gap at the start and pairs of two forced agents are left out, as
// in collision_loss. Mean over present agents and steps.
torch::Tensor headway_loss(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& present,
                           const torch::Tensor& forced, const torch::Tensor& start, double time_s, double gap_m);

// Rolls out every window of `data` (no augmentation, mean actions) and measures it.
EvalStats evaluate(ImapNet& net, const WindowDataset& data, int batch_size, double huber_delta = 1.0,
                   double heading_weight = 1.0);

// Trains (or resumes). Refuses to overwrite an existing `out` without force (unless resuming
// from it). Deterministic for a seed and thread count; a resumed run equals the uninterrupted
// one. `log` receives one line per epoch (may be null).
TrainResult train_imap(const TrainConfig& config, const WindowDataset& train, const WindowDataset& val,
                       std::ostream* log);

// The training loop shared with other model families (agents/sampp trains through it): the
// model is reached only through these hooks; the data order, augmentation, learning-rate
// schedule, clipping, validation, best model, checkpoint, CSV log, progress bar and resume are
// this one code path. config.model, config.nlls and config.heading_weight are the IMAP path's.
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

// The checks train_imap makes before building anything (output guard, empty data, sizes).
void check_train_inputs(const TrainConfig& config, const WindowDataset& train, const WindowDataset& val);
// Runs (or resumes) the loop; config.augment is used as given. Deterministic for a seed and
// thread count when the module was built right after torch::manual_seed(config.seed).
TrainHistory run_training(const TrainConfig& config, const TrainHooks& hooks, const WindowDataset& train,
                          const WindowDataset& val, std::ostream* log);

// Accumulates EvalStats from predicted positions, window by window (shared with agents/sampp).
class PredictionMetrics {
 public:
  PredictionMetrics(const WindowConfig& window, double dt_s) : w_(window), dt_s_(dt_s) {}
  // pred_xy [B, A, horizon, 2] for steps t0 + 1 .. t0 + horizon; valid [B, A, horizon]: the
  // (agent, step) pairs that count; loss: the batch's loss, a mean over those pairs.
  void add(const SceneTensors& batch, const torch::Tensor& pred_xy, const torch::Tensor& valid, double loss);
  EvalStats result() const;

 private:
  WindowConfig w_;
  double dt_s_;
  EvalStats st_;
  double loss_sum_ = 0, loss_n_ = 0, ade_ = 0, fde_ = 0, adem_ = 0, fdem_ = 0, cvade_ = 0, cvfde_ = 0;
};

// Paths of the side files written next to the model.
std::filesystem::path checkpoint_path(const std::filesystem::path& out);
std::filesystem::path csv_path(const std::filesystem::path& out);

}  // namespace imapsim::imap
