#include "agents/imap/model_io.h"

#include <nlohmann/json.hpp>

#include "env/core/error.h"

namespace imapsim::imap {

namespace fs = std::filesystem;
using nlohmann::json;

std::string header_json(const ImapConfig& c, const WindowConfig& w, const std::string& record) {
  json j;
  j["format"] = kModelFormat;
  j["variant"] = std::string(to_string(c.variant));
  j["hidden"] = c.hidden, j["gnn_width"] = c.gnn_width, j["embed"] = c.embed;
  j["intent_heads"] = c.intent_heads, j["gnn_iterations"] = c.gnn_iterations, j["damping"] = c.damping;
  j["position_scale_m"] = c.position_scale_m, j["edge_scale_m"] = c.edge_scale_m;
  j["speed_scale_mps"] = c.speed_scale_mps, j["size_scale_m"] = c.size_scale_m;
  j["init_log_std"] = c.init_log_std;
  j["dynamics"] = {{"dt_s", c.dynamics.dt_s}, {"max_accel_mps2", c.dynamics.max_accel_mps2},
                   {"max_yaw_rate_radps", c.dynamics.max_yaw_rate_radps},
                   {"min_speed_mps", c.dynamics.min_speed_mps}};
  j["window"] = {{"history_steps", w.history_steps}, {"horizon", w.horizon}, {"max_agents", w.max_agents},
                 {"agent_radius_m", w.agent_radius_m}, {"max_polylines", w.max_polylines},
                 {"points_per_segment", w.points_per_segment}, {"map_radius_m", w.map_radius_m}};
  j["record"] = json::parse(record.empty() ? "{}" : record);
  return j.dump(1);
}

void parse_header_json(const std::string& text, const std::string& where, ImapConfig* c,
                       WindowConfig* w, std::string* record) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    IMAPSIM_FAIL(where, ": model header is not JSON: ", e.what());
  }
  auto need = [&](const json& o, const char* key, auto& out, const std::string& prefix) {
    if (!o.is_object() || !o.contains(key)) IMAPSIM_FAIL(where, ": model header lacks '", prefix, key, "'");
    try {
      using T = std::decay_t<decltype(out)>;
      const json& v = o.at(key);
      if constexpr (std::is_same_v<T, int>) {
        if (!v.is_number_integer()) IMAPSIM_FAIL(where, ": model header '", prefix, key, "' is not an integer: ", v.dump());
      }
      out = v.get<T>();
    } catch (const json::exception& e) {
      IMAPSIM_FAIL(where, ": model header '", prefix, key, "': ", e.what());
    }
  };
  std::string format, variant;
  need(j, "format", format, "");
  if (format != kModelFormat) IMAPSIM_FAIL(where, ": model format '", format, "', expected '", kModelFormat, "'");
  need(j, "variant", variant, "");
  const auto v = parse_variant(variant);
  if (!v) IMAPSIM_FAIL(where, ": unknown model variant '", variant, "'");
  c->variant = *v;
  need(j, "hidden", c->hidden, ""), need(j, "gnn_width", c->gnn_width, ""), need(j, "embed", c->embed, "");
  need(j, "intent_heads", c->intent_heads, ""), need(j, "gnn_iterations", c->gnn_iterations, "");
  need(j, "damping", c->damping, ""), need(j, "position_scale_m", c->position_scale_m, "");
  need(j, "edge_scale_m", c->edge_scale_m, ""), need(j, "speed_scale_mps", c->speed_scale_mps, "");
  need(j, "size_scale_m", c->size_scale_m, ""), need(j, "init_log_std", c->init_log_std, "");
  if (!j.contains("dynamics")) IMAPSIM_FAIL(where, ": model header lacks 'dynamics'");
  const json& d = j.at("dynamics");
  need(d, "dt_s", c->dynamics.dt_s, "dynamics."), need(d, "max_accel_mps2", c->dynamics.max_accel_mps2, "dynamics.");
  need(d, "max_yaw_rate_radps", c->dynamics.max_yaw_rate_radps, "dynamics.");
  need(d, "min_speed_mps", c->dynamics.min_speed_mps, "dynamics.");
  if (!j.contains("window")) IMAPSIM_FAIL(where, ": model header lacks 'window'");
  const json& wj = j.at("window");
  need(wj, "history_steps", w->history_steps, "window."), need(wj, "horizon", w->horizon, "window.");
  need(wj, "max_agents", w->max_agents, "window."), need(wj, "agent_radius_m", w->agent_radius_m, "window.");
  need(wj, "max_polylines", w->max_polylines, "window.");
  need(wj, "points_per_segment", w->points_per_segment, "window.");
  need(wj, "map_radius_m", w->map_radius_m, "window.");
  if (record) *record = j.contains("record") ? j.at("record").dump() : "{}";
}

void save_model(const fs::path& path, ImapNet& net, const WindowConfig& window, const std::string& record) {
  torch::serialize::OutputArchive ar;
  net->save(ar);
  ar.write("imapsim_header", c10::IValue(header_json(net->config(), window, record)));
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp";
  ar.save_to(tmp.string());
  fs::rename(tmp, path);
}

LoadedModel load_model(const fs::path& path) {
  if (!fs::exists(path)) IMAPSIM_FAIL(path.string(), ": model file does not exist");
  torch::serialize::InputArchive ar;
  try {
    ar.load_from(path.string());
  } catch (const c10::Error& e) {
    IMAPSIM_FAIL(path.string(), ": not a LibTorch archive (", e.what_without_backtrace(), ")");
  }
  c10::IValue header;
  if (!ar.try_read("imapsim_header", header) || !header.isString())
    IMAPSIM_FAIL(path.string(), ": no 'imapsim_header' in the archive: not an IMAP model file");
  LoadedModel m;
  parse_header_json(header.toStringRef(), path.string(), &m.config, &m.window, &m.record_json);
  m.net = ImapNet(m.config);
  try {
    m.net->load(ar);
  } catch (const c10::Error& e) {
    IMAPSIM_FAIL(path.string(), ": parameters do not match the header's model: ", e.what_without_backtrace());
  }
  return m;
}

}  // namespace imapsim::imap
