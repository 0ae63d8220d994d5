#include "agents/imap/imap_predictor.h"

#include "agents/imap/imap_controller.h"
#include "env/core/error.h"

namespace imapsim::imap {

ImapPredictor::ImapPredictor(ImapNet net, ActionMode mode, std::uint64_t seed)
    : net_(std::move(net)), mode_(mode), seed_(seed) {
  IMAPSIM_CHECK(!net_.is_empty(), "ImapPredictor needs a network");
}

ImapPredictor::ImapPredictor(std::shared_ptr<const LoadedModel> model, ActionMode mode, std::uint64_t seed)
    : ImapPredictor(model ? model->net : ImapNet{nullptr}, mode, seed) {
  model_ = std::move(model);
}

void ImapPredictor::prepare(const learning::PredictionScene& ps, int horizon) {
  IMAPSIM_CHECK(ps.scene.states.dim() == 4 && ps.scene.states.size(0) >= 1,
                "a prediction scene holds [B >= 1, A, T, 5] states, got ", ps.scene.states.sizes());
  IMAPSIM_CHECK(ps.ego_index >= 0 && ps.ego_index < ps.num_agents(), "ego index ", ps.ego_index, " of ",
                ps.num_agents(), " agents");
  IMAPSIM_CHECK(horizon >= 1, "horizon ", horizon);
  torch::NoGradGuard no_grad;
  encoding_ = encode_history(net_, ps.scene, ps.current, ps.history_steps);
  horizon_ = horizon, ego_ = ps.ego_index;
  repeated_.clear();
  // A fresh generator per scene: a sampled prediction depends on the seed, not on how many
  // predictions earlier scenes drew.
  if (mode_ == ActionMode::kSample) generator_ = at::detail::createCPUGenerator(seed_);
}

const HistoryEncoding& ImapPredictor::repeated(long m) {
  auto it = repeated_.find(m);
  if (it == repeated_.end()) it = repeated_.emplace(m, repeat_encoding(encoding_, m)).first;
  return it->second;
}

learning::Prediction ImapPredictor::predict_all() {
  IMAPSIM_CHECK(horizon_ > 0, "ImapPredictor::predict_all before prepare");
  torch::NoGradGuard no_grad;
  RolloutOptions o;
  o.horizon = horizon_;
  o.mode = mode_;
  o.generator = generator_;
  learning::Prediction p;
  p.states = rollout(net_, encoding_, o).states;
  p.mask = encoding_.mask.unsqueeze(-1).expand({p.states.size(0), p.states.size(1), horizon_}).contiguous();
  return p;
}

learning::Prediction ImapPredictor::predict(const torch::Tensor& ego_states) {
  IMAPSIM_CHECK(horizon_ > 0, "ImapPredictor::predict before prepare");
  IMAPSIM_CHECK(encoding_.state0.size(0) == 1, "ImapPredictor::predict plans in one scene (B = 1), got ",
                encoding_.state0.size(0));
  IMAPSIM_CHECK(encoding_.mask[0][ego_].item<float>() > 0.5f, "the ego (agent ", ego_,
                ") is not valid at the current step");
  IMAPSIM_CHECK(ego_states.dim() == 3 && ego_states.size(1) == horizon_ && ego_states.size(2) == 5,
                "ego states must be [M, ", horizon_, ", 5], got ", ego_states.sizes());
  torch::NoGradGuard no_grad;
  const long m = ego_states.size(0);
  const auto& enc = repeated(m);
  const long a = enc.state0.size(1);
  const auto opts = enc.state0.options();
  RolloutOptions o;
  o.horizon = horizon_;
  o.mode = mode_;
  o.generator = generator_;
  o.forced_mask = torch::zeros({m, a}, opts);
  o.forced_mask.select(1, ego_).fill_(1.0);
  o.forced_states = torch::zeros({m, a, horizon_, 5}, opts);
  o.forced_states.select(1, ego_).copy_(ego_states);
  auto r = rollout(net_, enc, o);
  count(m);
  learning::Prediction p;
  p.states = r.states;
  p.mask = enc.mask.unsqueeze(-1).expand({m, a, horizon_}).clone();
  p.mask.select(1, ego_).zero_();
  return p;
}

void register_imap_predictor() {
  learning::register_predictor("imap", [](const learning::PredictorOptions& o) -> std::shared_ptr<learning::Predictor> {
    return std::make_shared<ImapPredictor>(load_model_cached(o.model_file));
  });
}

}  // namespace imapsim::imap
