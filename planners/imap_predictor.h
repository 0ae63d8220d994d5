#pragma once
// Interactive prediction with the IMAP policy (paper section 4): the ego is an agent inside the
// policy, teacher-forced along each candidate's states, and the others react. The history is
// encoded once per plan (prepare) and shared by all M candidates (repeat_encoding), so a
// CEM iteration costs one batched rollout of M scenes.
#include <map>

#include "agents/imap/imap_model.h"
#include "agents/imap/rollout.h"
#include "planners/predictor.h"

namespace imapsim::planners {

class ImapPredictor final : public Predictor {
 public:
  // The mean action (kMean) gives a deterministic prediction; kSample needs `seed`.
  explicit ImapPredictor(imap::ImapNet net, imap::ActionMode mode = imap::ActionMode::kMean,
                         std::uint64_t seed = 0);

  std::string_view name() const override { return "imap"; }
  bool reactive() const override { return true; }
  void prepare(const PlanningScene& scene, int horizon) override;
  Prediction predict(const torch::Tensor& ego_states) override;

  const imap::HistoryEncoding& encoding() const { return encoding_; }

 private:
  const imap::HistoryEncoding& repeated(long m);

  imap::ImapNet net_;
  imap::ActionMode mode_;
  std::uint64_t seed_;
  std::optional<torch::Generator> generator_;
  int horizon_ = 0, ego_ = 0;
  imap::HistoryEncoding encoding_;
  // repeat_encoding for each batch size used since prepare() (M for ILF, 1 for IBR and the
  // final prediction): repeated once per plan, not once per CEM iteration.
  std::map<long, imap::HistoryEncoding> repeated_;
};

}  // namespace imapsim::planners
