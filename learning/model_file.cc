#include "learning/model_file.h"

#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "env/core/error.h"

namespace imapsim::learning {

namespace fs = std::filesystem;
using nlohmann::json;

void save_model_file(const fs::path& path, const torch::nn::Module& module, const std::string& header_json) {
  torch::serialize::OutputArchive ar;
  module.save(ar);
  ar.write(kModelHeaderKey, c10::IValue(header_json));
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp";
  try {
    ar.save_to(tmp.string());
  } catch (const c10::Error& e) {
    IMAPSIM_FAIL(path.string(), ": cannot write the model file (", e.what_without_backtrace(), ")");
  }
  fs::rename(tmp, path);
}

std::string read_model_file(const fs::path& path, torch::serialize::InputArchive& ar, const std::string& kind) {
  if (!fs::exists(path)) IMAPSIM_FAIL(path.string(), ": model file does not exist");
  try {
    ar.load_from(path.string());
  } catch (const c10::Error& e) {
    IMAPSIM_FAIL(path.string(), ": not a LibTorch archive (", e.what_without_backtrace(), ")");
  }
  c10::IValue header;
  if (!ar.try_read(kModelHeaderKey, header) || !header.isString())
    IMAPSIM_FAIL(path.string(), ": no '", kModelHeaderKey, "' in the archive: not ", kind, " model file");
  return header.toStringRef();
}

void load_model_parameters(const fs::path& path, torch::nn::Module& module, torch::serialize::InputArchive& ar) {
  std::vector<std::pair<std::string, std::vector<int64_t>>> expected;
  for (const auto& p : module.named_parameters()) expected.emplace_back(p.key(), p.value().sizes().vec());
  try {
    module.load(ar);
  } catch (const c10::Error& e) {
    IMAPSIM_FAIL(path.string(), ": parameters do not match the header's model: ", e.what_without_backtrace());
  }
  const auto loaded = module.named_parameters();
  for (const auto& [name, shape] : expected) {
    const auto got = loaded[name].sizes().vec();
    if (got != shape)
      IMAPSIM_FAIL(path.string(), ": parameters do not match the header's model: '", name, "' has shape ",
                   c10::IntArrayRef(got), ", the header's sizes give ", c10::IntArrayRef(shape));
  }
}

json window_header_json(const WindowConfig& w) {
  json j = {{"history_steps", w.history_steps}, {"horizon", w.horizon}, {"max_agents", w.max_agents},
            {"agent_radius_m", w.agent_radius_m}, {"max_polylines", w.max_polylines},
            {"points_per_segment", w.points_per_segment}, {"map_radius_m", w.map_radius_m},
            {"map_selection", std::string(to_string(w.map_selection))}};
  return j;
}

std::string finish_header_json(json header, const std::string& record_json) {
  header["record"] = json::parse(record_json.empty() ? "{}" : record_json);
  return header.dump(1);
}

ModelHeaderReader::ModelHeaderReader(const std::string& text, std::string where) : where_(std::move(where)) {
  try {
    doc_ = std::make_unique<json>(json::parse(text));
  } catch (const json::exception& e) {
    IMAPSIM_FAIL(where_, ": model header is not JSON: ", e.what());
  }
}

ModelHeaderReader::~ModelHeaderReader() = default;

template <class T>
void ModelHeaderReader::read(const json& o, const char* key, const std::string& prefix, T& out) const {
  if (!o.is_object() || !o.contains(key)) IMAPSIM_FAIL(where_, ": model header lacks '", prefix, key, "'");
  const json& v = o.at(key);
  if constexpr (std::is_same_v<T, int>) {
    if (!v.is_number_integer())
      IMAPSIM_FAIL(where_, ": model header '", prefix, key, "' is not an integer: ", v.dump());
  } else if constexpr (std::is_same_v<T, double>) {
    if (!v.is_number()) IMAPSIM_FAIL(where_, ": model header '", prefix, key, "' is not a number: ", v.dump());
  } else {
    static_assert(std::is_same_v<T, std::string>);
    if (!v.is_string()) IMAPSIM_FAIL(where_, ": model header '", prefix, key, "' is not a string: ", v.dump());
  }
  try {
    out = v.get<T>();  // an integer outside int's range
  } catch (const json::exception& e) {
    IMAPSIM_FAIL(where_, ": model header '", prefix, key, "': ", e.what());
  }
}

const json& ModelHeaderReader::object(const char* key) const {
  if (!(*doc_).is_object() || !(*doc_).contains(key)) IMAPSIM_FAIL(where_, ": model header lacks '", key, "'");
  return (*doc_).at(key);
}

void ModelHeaderReader::need(const char* key, int& out) const { read((*doc_), key, "", out); }
void ModelHeaderReader::need(const char* key, double& out) const { read((*doc_), key, "", out); }
void ModelHeaderReader::need(const char* key, std::string& out) const { read((*doc_), key, "", out); }
void ModelHeaderReader::need(const char* obj, const char* key, int& out) const {
  read(object(obj), key, std::string(obj) + ".", out);
}
void ModelHeaderReader::need(const char* obj, const char* key, double& out) const {
  read(object(obj), key, std::string(obj) + ".", out);
}

bool ModelHeaderReader::has(const char* key) const { return (*doc_).is_object() && (*doc_).contains(key); }
bool ModelHeaderReader::has(const char* obj, const char* key) const {
  return has(obj) && (*doc_).at(obj).is_object() && (*doc_).at(obj).contains(key);
}

void ModelHeaderReader::need_format(const char* expected) const {
  std::string format;
  need("format", format);
  if (format != expected) IMAPSIM_FAIL(where_, ": model format '", format, "', expected '", expected, "'");
}

void ModelHeaderReader::window(WindowConfig* w) const {
  need("window", "history_steps", w->history_steps), need("window", "horizon", w->horizon);
  need("window", "max_agents", w->max_agents), need("window", "agent_radius_m", w->agent_radius_m);
  need("window", "max_polylines", w->max_polylines);
  need("window", "points_per_segment", w->points_per_segment);
  need("window", "map_radius_m", w->map_radius_m);
  w->map_selection = MapSelection::kCentre;  // models written before the field existed
  if (has("window", "map_selection")) {
    const json& v = (*doc_).at("window").at("map_selection");
    const auto m = v.is_string() ? parse_map_selection(v.get<std::string>()) : std::nullopt;
    if (!m) IMAPSIM_FAIL(where_, ": model header 'window.map_selection' is not \"centre\" or \"agents\": ", v.dump());
    w->map_selection = *m;
  }
}

std::string ModelHeaderReader::record() const {
  return (*doc_).is_object() && (*doc_).contains("record") ? (*doc_).at("record").dump() : "{}";
}

}  // namespace imapsim::learning
