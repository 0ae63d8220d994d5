#pragma once
// The file layout every imapsim model file shares (IMAP: agents/imap/model_io.cc, SAMPP: agents/sampp/sampp.cc):
// one LibTorch archive (torch::serialize) holding the module's parameters and buffers plus a
// JSON header string under the key kModelHeaderKey. The header carries a format tag
// ("imapsim-imap-v1", "imapsim-sampp-v1"), the model's sizes and normalisation, the window
// layout (object "window", the same fields for every model) and a free-form training record
// (object "record"). This file holds what does not depend on the model: writing the archive
// atomically, reading it and its header, loading parameters with a shape check, the window
// object, and typed header fields whose errors name the file and the field. The format tags and
// the model fields stay with each model's own reader and writer.
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json_fwd.hpp>
#include <torch/torch.h>

#include "learning/dataset.h"

namespace imapsim::learning {

inline constexpr const char* kModelHeaderKey = "imapsim_header";

// Writes `module`'s parameters and buffers and `header_json` to `path` atomically (a temporary
// file renamed into place), creating the parent folders. Throws Error naming the file.
void save_model_file(const std::filesystem::path& path, const torch::nn::Module& module,
                     const std::string& header_json);

// Loads the archive at `path` into `ar` and returns its header string. Throws Error naming the
// file when it does not exist, is not a LibTorch archive, or has no header (the message says
// "not <kind> model file", e.g. kind = "an IMAP").
std::string read_model_file(const std::filesystem::path& path, torch::serialize::InputArchive& ar,
                            const std::string& kind);

// module.load(ar), then checks that every parameter kept the shape the module was built with:
// Module::load replaces tensors whatever their shape, so a header whose sizes disagree with the
// stored parameters would otherwise only fail later, in forward. Throws Error naming `path`.
void load_model_parameters(const std::filesystem::path& path, torch::nn::Module& module,
                           torch::serialize::InputArchive& ar);

// The header's "window" object.
nlohmann::json window_header_json(const WindowConfig& window);
// `header` with "record" = record_json (parsed; "" is "{}"), as the indented text files store.
std::string finish_header_json(nlohmann::json header, const std::string& record_json);

// Reads a model header's fields; every error names `where` (the file) and the field.
class ModelHeaderReader {
 public:
  // Throws Error when `text` is not JSON.
  ModelHeaderReader(const std::string& text, std::string where);
  ~ModelHeaderReader();

  // Top-level field `key`; an int must be a JSON integer, a double a number, a string a string.
  void need(const char* key, int& out) const;
  void need(const char* key, double& out) const;
  void need(const char* key, std::string& out) const;
  // Field `key` of the object `object` (errors say "object.key").
  void need(const char* object, const char* key, int& out) const;
  void need(const char* object, const char* key, double& out) const;

  // Whether the header has `key` (fields added after the first models are optional).
  bool has(const char* key) const;
  bool has(const char* object, const char* key) const;

  // Throws Error unless "format" is `expected` (the message quotes both).
  void need_format(const char* expected) const;
  // The "window" object into *window.
  void window(WindowConfig* window) const;
  // The "record" object as JSON text, "{}" when absent.
  std::string record() const;

  const std::string& where() const { return where_; }

 private:
  template <class T>
  void read(const nlohmann::json& object, const char* key, const std::string& prefix, T& out) const;
  const nlohmann::json& object(const char* key) const;

  std::unique_ptr<nlohmann::json> doc_;  // the parsed header (only model_file.cc sees its type)
  std::string where_;
};

}  // namespace imapsim::learning
