#pragma once
// Training SAMPP* / SAMPP*(plan) through the shared training loop (learning::run_training): the same
// windows, augmentation, Adam schedule (warm-up + cosine), clipping, validation pass, best model,
// checkpoint/resume, CSV log, progress bar, determinism and overwrite guard. Only the model,
// its loss and its file format differ.
//
// Loss: Huber (delta = TrainLoopConfig::huber_delta) on x and y of the predicted positions, summed
// over the two coordinates, averaged over the (agent, step) pairs where the agent is present at
// the current step and valid at the step. The plan variant gets no loss on the ego (agent 0),
// whose future it is given; its validation metrics also leave the ego out.
#include <ostream>
#include <vector>

#include "agents/sampp/sampp_model.h"
#include "learning/dataset.h"
#include "learning/training_loop.h"

namespace imapsim::sampp {

struct SamppTrainConfig {
  SamppConfig model;
  learning::TrainLoopConfig train;  // loop settings; heading_weight and the reaction-loss weights are unused
};

struct SamppTrainResult {
  std::vector<learning::EpochRecord> epochs;
  int best_epoch = -1;
  SamppNet net{nullptr};  // parameters after the last epoch
};

// Mask of the (agent, step) pairs that count for `net` on a window batch: [B, A, horizon].
torch::Tensor target_mask(const SamppConfig& config, const learning::SceneTensors& batch, int current);
// Masked Huber position loss; pred [B, A, H, 2], target [B, A, H, >= 2], mask [B, A, H].
torch::Tensor position_loss(const torch::Tensor& pred, const torch::Tensor& target, const torch::Tensor& mask,
                            double huber_delta);
// ADE/FDE of the network on every window (no augmentation).
learning::EvalStats evaluate_sampp(SamppNet& net, const learning::WindowDataset& data, int batch_size,
                               double huber_delta = 1.0);

// Trains (or resumes). The model's horizon and history must equal the windows'.
SamppTrainResult train_sampp(const SamppTrainConfig& config, const learning::WindowDataset& train,
                             const learning::WindowDataset& val, std::ostream* log);

}  // namespace imapsim::sampp
