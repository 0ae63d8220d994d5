#pragma once
// Training SAMPP* / SAMPP*(plan) through the IMAP trainer's loop (imap::run_training): the same
// windows, augmentation, Adam schedule (warm-up + cosine), clipping, validation pass, best model,
// checkpoint/resume, CSV log, progress bar, determinism and overwrite guard. Only the model,
// its loss and its file format differ.
//
// Loss: Huber (delta = TrainConfig::huber_delta) on x and y of the predicted positions, summed
// over the two coordinates, averaged over the (agent, step) pairs where the agent is present at
// the current step and valid at the step. The plan variant gets no loss on the ego (agent 0),
// whose future it is given; its validation metrics also leave the ego out.
#include <ostream>
#include <vector>

#include "agents/imap/dataset.h"
#include "agents/imap/trainer.h"
#include "agents/sampp/sampp_model.h"

namespace imapsim::sampp {

struct SamppTrainConfig {
  SamppConfig model;
  imap::TrainConfig train;  // loop settings; train.model, nlls and heading_weight are unused
};

struct SamppTrainResult {
  std::vector<imap::EpochRecord> epochs;
  int best_epoch = -1;
  SamppNet net{nullptr};  // parameters after the last epoch
};

// Mask of the (agent, step) pairs that count for `net` on a window batch: [B, A, horizon].
torch::Tensor target_mask(const SamppConfig& config, const imap::SceneTensors& batch, int current);
// Masked Huber position loss; pred [B, A, H, 2], target [B, A, H, >= 2], mask [B, A, H].
torch::Tensor position_loss(const torch::Tensor& pred, const torch::Tensor& target, const torch::Tensor& mask,
                            double huber_delta);
// ADE/FDE of the network on every window (no augmentation).
imap::EvalStats evaluate_sampp(SamppNet& net, const imap::WindowDataset& data, int batch_size,
                               double huber_delta = 1.0);

// Trains (or resumes). The model's horizon and history must equal the windows'.
SamppTrainResult train_sampp(const SamppTrainConfig& config, const imap::WindowDataset& train,
                             const imap::WindowDataset& val, std::ostream* log);

}  // namespace imapsim::sampp
