#pragma once
// One prediction interface for the whole project: the prediction table (`imapsim eval
// prediction`: every agent's future from its history), the planners (the others' futures given
// each candidate plan of the ego) and anything else that asks "where will they be". Every model
// family implements it once (constant velocity and log replay here, the IMAP policy in
// agents/imap, SAMPP* in agents/sampp) and registers it by name.
//
// Frames and indices: everything is in the scene's frame (the policy frame of SceneTensors,
// centred on the ego at the current step), and agents keep their index on the A axis of the
// scene, the ego's own row included.
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <torch/torch.h>

#include "learning/dataset.h"
#include "learning/scene_tensors.h"

namespace imapsim::learning {

// What a predictor sees: B scenes (B = 1 for a planning step) whose steps up to `current` are
// history and later ones the log.
struct PredictionScene {
  SceneTensors scene;
  int current = 10;          // index of the current step on the T axis
  int history_steps = 10;    // history encoded by a learned predictor (its window's history_steps)
  int ego_index = 0;         // the planned agent's row on the A axis

  int num_agents() const { return static_cast<int>(scene.states.size(1)); }
  torch::Tensor ego_state0() const { return scene.states[0][ego_index][current]; }  // [5]
  torch::Tensor agent_sizes() const { return scene.attr[0].narrow(-1, 0, 2); }     // [A, 2]
};

struct Prediction {
  // [N, A, H, 5] states at steps current + 1 .. current + H: N = B for predict_all; for predict
  // N = M, or 1 when the prediction does not depend on the ego plan (shared by every candidate).
  torch::Tensor states;
  torch::Tensor mask;  // [N, A, H] float: 1 where the agent exists (predict: 0 for the ego's row)
};

class Predictor {
 public:
  virtual ~Predictor() = default;
  virtual std::string_view name() const = 0;
  // Whether predict() depends on the ego states. A planner may call predict() once and reuse
  // the result when it does not.
  virtual bool reactive() const = 0;
  // The window a learned predictor was trained on (history, map budget and selection): the
  // scenes it is given should be built the same way. Null for the rule-based ones.
  virtual const WindowConfig* trained_window() const { return nullptr; }
  // Whether it reads the map (the prediction table notes "no map input" on map-less data).
  virtual bool uses_map() const { return false; }

  // Called once per scene, before predicting: everything that does not depend on an ego plan
  // (for IMAP: the history encoding) is computed here. Throws ContractError for a malformed
  // scene and Error for a horizon the predictor cannot cover.
  virtual void prepare(const PredictionScene& scene, int horizon) = 0;
  // Every agent of every scene from its history alone, the ego included: [B, A, H, 5].
  virtual Prediction predict_all() = 0;
  // The others' futures given the ego's candidate states [M, H, 5] (steps 1..H; B = 1).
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

// What a registered predictor is built from.
struct PredictorOptions {
  std::filesystem::path model_file;  // the learned ones' model file
  double dt_s = 0.1;                 // the scenes' step
};
using PredictorFactory = std::shared_ptr<Predictor> (*)(const PredictorOptions&);

// The registry of predictors by name. "constant_velocity" and "log_replay" are always there;
// agents/imap adds "imap", agents/sampp "sampp" and "sampp_plan" (their register functions).
// Registering a name again replaces nothing and is harmless; thread-safe.
void register_predictor(std::string_view name, PredictorFactory factory);
// Builds one; Error naming the known names when there is no such predictor.
std::shared_ptr<Predictor> make_predictor(std::string_view name, const PredictorOptions& options = {});
std::vector<std::string> predictor_names();

}  // namespace imapsim::learning
