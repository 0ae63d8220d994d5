#pragma once
// The IMAP policy as a predictor (paper section 4). predict_all: every agent rolled out closed
// loop from the encoded history (the prediction table's rows). predict: the ego is an agent
// inside the policy, teacher-forced along each candidate's states, and the others react. The
// history is encoded once per scene (prepare) and shared by all M candidates
// (repeat_encoding), so a CEM iteration costs one batched rollout of M scenes.
#include <filesystem>
#include <map>
#include <memory>

#include "agents/imap/imap_model.h"
#include "agents/imap/model_io.h"
#include "agents/imap/rollout.h"
#include "learning/predictor.h"

namespace imapsim::imap {

class ImapPredictor final : public learning::Predictor {
 public:
  // The mean action (kMean) gives a deterministic prediction; kSample needs `seed`.
  explicit ImapPredictor(ImapNet net, ActionMode mode = ActionMode::kMean, std::uint64_t seed = 0);
  // A loaded model file: its window is the predictor's trained_window().
  explicit ImapPredictor(std::shared_ptr<const LoadedModel> model, ActionMode mode = ActionMode::kMean,
                         std::uint64_t seed = 0);

  std::string_view name() const override { return "imap"; }
  bool reactive() const override { return true; }
  const learning::WindowConfig* trained_window() const override { return model_ ? &model_->window : nullptr; }
  bool uses_map() const override { return net_->config().variant == Variant::kMap; }
  void prepare(const learning::PredictionScene& scene, int horizon) override;
  learning::Prediction predict_all() override;
  learning::Prediction predict(const torch::Tensor& ego_states) override;

  const HistoryEncoding& encoding() const { return encoding_; }

 private:
  const HistoryEncoding& repeated(long m);

  std::shared_ptr<const LoadedModel> model_;  // null when built from a bare network
  ImapNet net_;
  ActionMode mode_;
  std::uint64_t seed_;
  std::optional<torch::Generator> generator_;
  int horizon_ = 0, ego_ = 0;
  HistoryEncoding encoding_;
  // repeat_encoding for each batch size used since prepare() (M for ILF, 1 for IBR and the
  // final prediction): repeated once per plan, not once per CEM iteration.
  std::map<long, HistoryEncoding> repeated_;
};

// Adds "imap" (learning::make_predictor with the model file; files are loaded once per process,
// load_model_cached) to the predictor registry. Idempotent.
void register_imap_predictor();

}  // namespace imapsim::imap
