#pragma once
// Predictions of the other agents for the planners: given the ego's candidate state sequences,
// return every agent's trajectory over the horizon. One interface for the interactive
// prediction (the IMAP policy reacting to each candidate, imap_predictor.h) and for the
// non-interactive baselines (constant velocity, log replay; SAMPP*(plan) later), so that the same
// CEM and reward compare them.
//
// Frames and indices: everything is in the scene's planning frame (the policy frame of
// SceneTensors, centred on the ego at the current step), and agents keep their index on the A
// axis of the scene, the ego's own row included (its mask is 0 in every prediction).
#include <string_view>

#include <torch/torch.h>

#include "learning/scene_tensors.h"

namespace imapsim::planners {

// The world as a planner sees it at one planning step.
struct PlanningScene {
  learning::SceneTensors scene;  // one scene (B = 1): steps up to `current` are history, later ones log
  int current = 10;          // index of the current step on the T axis
  int history_steps = 10;    // history encoded by the policy (its window's history_steps)
  int ego_index = 0;         // the planned agent's row on the A axis

  int num_agents() const { return static_cast<int>(scene.states.size(1)); }
  torch::Tensor ego_state0() const { return scene.states[0][ego_index][current]; }  // [5]
  torch::Tensor agent_sizes() const { return scene.attr[0].narrow(-1, 0, 2); }     // [A, 2]
};

struct Prediction {
  // [M or 1, A, H, 5] states at steps 1..H; a leading 1 when the prediction does not depend on
  // the ego plan (shared by every candidate).
  torch::Tensor states;
  torch::Tensor mask;  // [M or 1, A, H] float: 1 where the agent exists; 0 for the ego's row
};

class Predictor {
 public:
  virtual ~Predictor() = default;
  virtual std::string_view name() const = 0;
  // Whether predict() depends on the ego states. A planner may call predict() once and reuse
  // the result when it does not.
  virtual bool reactive() const = 0;
  // Called once per plan, before predict(): everything that does not depend on the ego plan
  // (for IMAP: the history encoding) is computed here. Throws ContractError for a malformed
  // scene or a horizon the predictor cannot cover.
  virtual void prepare(const PlanningScene& scene, int horizon) = 0;
  // ego_states [M, H, 5] (the candidates' unicycle states at steps 1..H).
  virtual Prediction predict(const torch::Tensor& ego_states) = 0;

  // Cost accounting for diagnostics and benchmarks: predict() calls and candidate rows rolled
  // out since the last reset_counters().
  long calls() const { return calls_; }
  long rows() const { return rows_; }
  void reset_counters() { calls_ = 0, rows_ = 0; }

 protected:
  void count(long rows) { ++calls_, rows_ += rows; }

 private:
  long calls_ = 0, rows_ = 0;
};

}  // namespace imapsim::planners
