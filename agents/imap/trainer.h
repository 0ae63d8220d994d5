#pragma once
// Model-based imitation learning of the IMAP policy (paper section 3.1, appendix C): BPTT
// through the differentiable unicycle over a teacher-forced history and a closed-loop rollout,
// Huber loss on positions and heading (no speed loss), masked by validity (learning/losses.h).
// The loop itself (schedule, clipping, validation, best model, checkpoint, CSV log) is the
// shared one of learning/training_loop.h; this file is the IMAP model's hooks into it.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "agents/imap/imap_model.h"
#include "learning/dataset.h"
#include "learning/prediction_metrics.h"
#include "learning/training_loop.h"

namespace imapsim::imap {

// The IMAP settings on top of the shared loop's (learning/training_loop.h).
struct TrainConfig : learning::TrainLoopConfig {
  ImapConfig model;          // variant and sizes of the network
  bool nlls = false;         // map_nlls: NLLS-perturbed windows during training
  // Fine-tuning: start from this model file's parameters (same variant and architecture) with a
  // new optimiser and schedule.
  std::optional<std::filesystem::path> init;
};

struct TrainResult {
  std::vector<learning::EpochRecord> epochs;
  int best_epoch = -1;
  ImapNet net{nullptr};  // parameters after the last epoch
};

// Rolls out every window of `data` (no augmentation, mean actions) and measures it.
learning::EvalStats evaluate(ImapNet& net, const learning::WindowDataset& data, int batch_size, double huber_delta = 1.0,
                   double heading_weight = 1.0);

// Trains (or resumes). Refuses to overwrite an existing `out` without force (unless resuming
// from it). Deterministic for a seed and thread count; a resumed run equals the uninterrupted
// one. `log` receives one line per epoch (may be null).
TrainResult train_imap(const TrainConfig& config, const learning::WindowDataset& train, const learning::WindowDataset& val,
                       std::ostream* log);

}  // namespace imapsim::imap
