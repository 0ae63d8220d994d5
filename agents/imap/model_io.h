#pragma once
// Model files: one LibTorch archive (torch::serialize) holding the module's parameters and
// buffers plus a JSON header under the key "imapsim_header" with the format tag, variant, sizes,
// normalisation, window layout and a free-form training record, so that a loader rebuilds the
// right module without being told. The archive layout, the window object and the typed field
// reader are shared with SAMPP model files (model_file.h).
#include <filesystem>
#include <string>

#include "learning/dataset.h"
#include "agents/imap/imap_model.h"

namespace imapsim::imap {

inline constexpr const char* kModelFormat = "imapsim-imap-v1";

struct LoadedModel {
  ImapNet net{nullptr};
  ImapConfig config;
  learning::WindowConfig window;
  std::string record_json;  // training record written by the trainer ("{}" when none)
};

// Writes the model file (atomically: a temporary file renamed into place).
void save_model(const std::filesystem::path& path, ImapNet& net, const learning::WindowConfig& window,
                const std::string& record_json = "{}");
// Reads a model file; throws Error naming the file when it is not an IMAP model file or a
// field is missing or has the wrong type.
LoadedModel load_model(const std::filesystem::path& path);

// Header JSON <-> config (exposed for checkpoints).
std::string header_json(const ImapConfig& config, const learning::WindowConfig& window, const std::string& record_json);
void parse_header_json(const std::string& json, const std::string& where, ImapConfig* config,
                       learning::WindowConfig* window, std::string* record_json);

}  // namespace imapsim::imap
