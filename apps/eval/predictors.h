#pragma once
// The rows of the ablation table as predictors: each turns a batch of evaluation windows into
// single-mode future positions [B, A, horizon, 2] of every agent (window frame).
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "learning/featurize.h"
#include "learning/scene_tensors.h"

namespace imapsim::eval {

class Predictor {
 public:
  virtual ~Predictor() = default;
  // Positions [B, A, horizon, 2] from the history up to `current` (inference mode).
  virtual torch::Tensor predict(const learning::SceneTensors& scene, int current, int horizon) = 0;
  // True when the model reads the map (reported as "no map input" on map-less data).
  virtual bool uses_map() const { return false; }
  // How the windows it predicts must spend their map budget: the model's training rule (the
  // agents and their order are the same either way, so every row scores the same agents).
  virtual learning::MapSelection map_selection() const { return learning::MapSelection::kCentre; }
};

// Constant speed along the logged heading of the current step (the trainer's CV, and the
// speed feature of the policy's input: |logged velocity|).
std::unique_ptr<Predictor> make_constant_velocity_predictor(double dt_s = 0.1);

// Closed-loop mean-action rollout of every agent with an IMAP model file: teacher-forced
// history encoding over the window's history, then the policy drives all agents.
std::unique_ptr<Predictor> make_imap_predictor(const std::filesystem::path& model_file);

// SAMPP* / SAMPP*(plan) model files (agents/sampp). Throws Error when this build has no SAMPP.
std::unique_ptr<Predictor> make_sampp_predictor(const std::filesystem::path& model_file);

// A row of the table: display name, JSON name, default model file name (empty for CV).
struct RowSpec {
  std::string key;      // "cv", "sampp", "sampp_plan", "no_interact", "interact", "map", "map_nlls"
  std::string label;    // "SAMPP*", "+Map", ...
  std::string default_file;  // inside the models directory
  bool ego_future_is_input = false;  // SAMPP*(plan): the ego's logged future is given, not predicted
};
const std::vector<RowSpec>& table_rows();

}  // namespace imapsim::eval
