#pragma once
// The SAMPP baseline's public API: model files and prediction (used by `imapsim eval` and the
// planners' SAMPP*(plan) predictions).
//
// A model file is one LibTorch archive (torch::serialize) with the module's parameters and a
// JSON header under the key "imapsim_header" (the same key as IMAP model files, a different
// format tag): format, variant, sizes, normalisation, window layout and the training record.
#include <filesystem>
#include <string>

#include "learning/dataset.h"
#include "learning/scene_tensors.h"
#include "agents/sampp/sampp_model.h"

namespace imapsim::sampp {

inline constexpr const char* kSamppFormat = "imapsim-sampp-v1";

struct LoadedSampp {
  SamppNet net{nullptr};
  SamppConfig config;
  learning::WindowConfig window;
  std::string record_json;  // training record ("{}" when none)
};

// Writes the model file atomically (a temporary file renamed into place).
void save_sampp(const std::filesystem::path& path, SamppNet& net, const learning::WindowConfig& window,
                const std::string& record_json = "{}");
// Reads a model file; throws Error naming the file when it is missing, not a LibTorch archive,
// not a SAMPP model (e.g. an IMAP model), or a header field is missing or mistyped.
LoadedSampp load_sampp(const std::filesystem::path& path);
// True when `path` is a LibTorch archive whose header carries kSamppFormat; never throws.
bool is_sampp_model_file(const std::filesystem::path& path);

// Header JSON <-> config (exposed for checkpoints).
std::string sampp_header_json(const SamppConfig& config, const learning::WindowConfig& window,
                              const std::string& record_json);
void parse_sampp_header(const std::string& json, const std::string& where, SamppConfig* config,
                        learning::WindowConfig* window, std::string* record_json);

// Predicted positions [B, A, horizon, 2] (window frame, metres) for every agent of the batch,
// from the history up to `current` (and, for the plan variant, the ego's = agent 0's logged
// future states[:, 0, current+1 .. current+horizon]; the ego's rows are then that given future
// where it is valid). No gradient; the net is put in eval mode.
torch::Tensor predict_positions(SamppNet& net, const learning::SceneTensors& scene, int current);

// The network's output with gradients (the trainer's forward): the plan variant reads the ego's
// future from scene.states / scene.valid at current + 1 .. current + horizon.
torch::Tensor forward_scene(SamppNet& net, const learning::SceneTensors& scene, int current);

}  // namespace imapsim::sampp
