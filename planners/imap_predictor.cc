#include "planners/imap_predictor.h"

#include "env/core/error.h"

namespace imapsim::planners {

ImapPredictor::ImapPredictor(imap::ImapNet net, imap::ActionMode mode, std::uint64_t seed)
    : net_(std::move(net)), mode_(mode), seed_(seed) {
  IMAPSIM_CHECK(!net_.is_empty(), "ImapPredictor needs a network");
}

void ImapPredictor::prepare(const PlanningScene& ps, int horizon) {
  IMAPSIM_CHECK(ps.scene.states.dim() == 4 && ps.scene.states.size(0) == 1,
                "a planning scene holds one scene (B = 1), got states ", ps.scene.states.sizes());
  IMAPSIM_CHECK(ps.ego_index >= 0 && ps.ego_index < ps.num_agents(), "ego index ", ps.ego_index, " of ",
                ps.num_agents(), " agents");
  IMAPSIM_CHECK(horizon >= 1, "horizon ", horizon);
  torch::NoGradGuard no_grad;
  encoding_ = imap::encode_history(net_, ps.scene, ps.current, ps.history_steps);
  IMAPSIM_CHECK(encoding_.mask[0][ps.ego_index].item<float>() > 0.5f, "the ego (agent ", ps.ego_index,
                ") is not valid at the current step ", ps.current);
  horizon_ = horizon, ego_ = ps.ego_index;
  repeated_.clear();
  // A fresh generator per plan: a sampled prediction depends on the seed, not on how many
  // predictions earlier plans drew.
  if (mode_ == imap::ActionMode::kSample) generator_ = at::detail::createCPUGenerator(seed_);
}

const imap::HistoryEncoding& ImapPredictor::repeated(long m) {
  auto it = repeated_.find(m);
  if (it == repeated_.end()) it = repeated_.emplace(m, imap::repeat_encoding(encoding_, m)).first;
  return it->second;
}

Prediction ImapPredictor::predict(const torch::Tensor& ego_states) {
  IMAPSIM_CHECK(horizon_ > 0, "ImapPredictor::predict before prepare");
  IMAPSIM_CHECK(ego_states.dim() == 3 && ego_states.size(1) == horizon_ && ego_states.size(2) == 5,
                "ego states must be [M, ", horizon_, ", 5], got ", ego_states.sizes());
  torch::NoGradGuard no_grad;
  const long m = ego_states.size(0);
  const auto& enc = repeated(m);
  const long a = enc.state0.size(1);
  const auto opts = enc.state0.options();
  imap::RolloutOptions o;
  o.horizon = horizon_;
  o.mode = mode_;
  o.generator = generator_;
  o.forced_mask = torch::zeros({m, a}, opts);
  o.forced_mask.select(1, ego_).fill_(1.0);
  o.forced_states = torch::zeros({m, a, horizon_, 5}, opts);
  o.forced_states.select(1, ego_).copy_(ego_states);
  auto r = imap::rollout(net_, enc, o);
  count(m);
  Prediction p;
  p.states = r.states;
  p.mask = enc.mask.unsqueeze(-1).expand({m, a, horizon_}).clone();
  p.mask.select(1, ego_).zero_();
  return p;
}

}  // namespace imapsim::planners
