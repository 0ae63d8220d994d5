#pragma once
// Rolling the IMAP policy through the differentiable unicycle: teacher-forced history encoding
// from h = 0, then a closed-loop rollout, optionally with chosen agents (the ego) forced along a
// given state sequence so that the others react to it. Batched over scenes or over candidates
// of one scene (repeat_encoding), as ILF-MPC needs.
#include <optional>

#include <torch/torch.h>

#include "agents/imap/imap_model.h"
#include "learning/scene_tensors.h"

namespace imapsim::imap {

// State after teacher-forced history encoding: everything a rollout starts from.
struct HistoryEncoding {
  torch::Tensor hidden;   // [B, A, H] after the current step
  torch::Tensor mu;       // [B, A, 2] policy output at the current step
  torch::Tensor state0;   // [B, A, 5] current (logged) states
  torch::Tensor mask;     // [B, A] agents present at the current step
  torch::Tensor attr;     // [B, A, kAgentAttrDim]
  MapEncoding map;
};

struct RolloutOptions {
  int horizon = 30;
  ActionMode mode = ActionMode::kMean;
  std::optional<torch::Generator> generator;  // required for kSample
  // Optional teacher forcing during the rollout: where forced_mask [B, A] is 1 the agent's state
  // at rollout step k (k = 1..horizon) is forced_states[:, :, k-1] instead of the unicycle's.
  torch::Tensor forced_mask;
  torch::Tensor forced_states;  // [B, A, horizon, 5]
};

struct RolloutResult {
  torch::Tensor states;   // [B, A, horizon, 5] states at current + 1 .. current + horizon
  torch::Tensor actions;  // [B, A, horizon, 2] actions applied at current .. current + horizon - 1
};

// Encodes steps [current - history_steps, current] of `scene` with teacher forcing (h = 0 at
// the first step). `current` is the time index of the current step in scene.states (T axis).
// An agent invalid at a history step is masked at that step and keeps its hidden state.
HistoryEncoding encode_history(ImapNet& net, const learning::SceneTensors& scene, int current, int history_steps);

// Repeats every scene of `enc` n times along the batch axis (scene b -> rows b*n .. b*n+n-1),
// so n candidate rollouts share one history encoding.
HistoryEncoding repeat_encoding(const HistoryEncoding& enc, long n);

// Closed-loop rollout from an encoding.
RolloutResult rollout(ImapNet& net, const HistoryEncoding& enc, const RolloutOptions& options);

}  // namespace imapsim::imap
