#pragma once
// Prediction quality of a model on training windows (ADE/FDE, moving vehicles, the constant
// velocity reference): what the training loop validates on and logs, for every model family.
// apps/eval/prediction_metrics.h is the paper's prediction table (per-scene sums, bootstrap);
// this is the per-epoch summary.
#include "learning/dataset.h"
#include "learning/scene_tensors.h"

namespace imapsim::learning {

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

}  // namespace imapsim::learning
