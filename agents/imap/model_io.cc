#include "agents/imap/model_io.h"

#include <nlohmann/json.hpp>

#include "learning/model_file.h"
#include "env/core/error.h"

namespace imapsim::imap {

namespace fs = std::filesystem;
using nlohmann::json;

std::string header_json(const ImapConfig& c, const learning::WindowConfig& w, const std::string& record) {
  json j;
  j["format"] = kModelFormat;
  j["variant"] = std::string(to_string(c.variant));
  j["hidden"] = c.hidden, j["gnn_width"] = c.gnn_width, j["embed"] = c.embed;
  j["intent_heads"] = c.intent_heads, j["gnn_iterations"] = c.gnn_iterations, j["damping"] = c.damping;
  j["position_scale_m"] = c.position_scale_m, j["edge_scale_m"] = c.edge_scale_m;
  j["speed_scale_mps"] = c.speed_scale_mps, j["size_scale_m"] = c.size_scale_m;
  j["init_log_std"] = c.init_log_std;
  j["architecture"] = c.local ? "local" : "paper";
  if (c.local) j["agent_prior_m"] = c.agent_prior_m, j["map_prior_m"] = c.map_prior_m;
  j["dynamics"] = {{"dt_s", c.dynamics.dt_s}, {"max_accel_mps2", c.dynamics.max_accel_mps2},
                   {"max_yaw_rate_radps", c.dynamics.max_yaw_rate_radps},
                   {"min_speed_mps", c.dynamics.min_speed_mps}};
  j["window"] = learning::window_header_json(w);
  return learning::finish_header_json(std::move(j), record);
}

void parse_header_json(const std::string& text, const std::string& where, ImapConfig* c,
                       learning::WindowConfig* w, std::string* record) {
  const learning::ModelHeaderReader h(text, where);
  h.need_format(kModelFormat);
  std::string variant;
  h.need("variant", variant);
  const auto v = parse_variant(variant);
  if (!v) IMAPSIM_FAIL(where, ": unknown model variant '", variant, "'");
  c->variant = *v;
  h.need("hidden", c->hidden), h.need("gnn_width", c->gnn_width), h.need("embed", c->embed);
  h.need("intent_heads", c->intent_heads), h.need("gnn_iterations", c->gnn_iterations);
  h.need("damping", c->damping), h.need("position_scale_m", c->position_scale_m);
  h.need("edge_scale_m", c->edge_scale_m), h.need("speed_scale_mps", c->speed_scale_mps);
  h.need("size_scale_m", c->size_scale_m), h.need("init_log_std", c->init_log_std);
  std::string architecture = "paper";  // models written before the field existed
  if (h.has("architecture")) h.need("architecture", architecture);
  if (architecture != "paper" && architecture != "local")
    IMAPSIM_FAIL(where, ": model header 'architecture' is '", architecture, "', expected 'paper' or 'local'");
  c->local = architecture == "local";
  if (c->local) h.need("agent_prior_m", c->agent_prior_m), h.need("map_prior_m", c->map_prior_m);
  h.need("dynamics", "dt_s", c->dynamics.dt_s), h.need("dynamics", "max_accel_mps2", c->dynamics.max_accel_mps2);
  h.need("dynamics", "max_yaw_rate_radps", c->dynamics.max_yaw_rate_radps);
  h.need("dynamics", "min_speed_mps", c->dynamics.min_speed_mps);
  h.window(w);
  if (record) *record = h.record();
}

void save_model(const fs::path& path, ImapNet& net, const learning::WindowConfig& window, const std::string& record) {
  learning::save_model_file(path, *net, header_json(net->config(), window, record));
}

LoadedModel load_model(const fs::path& path) {
  torch::serialize::InputArchive ar;
  const std::string header = learning::read_model_file(path, ar, "an IMAP");
  LoadedModel m;
  parse_header_json(header, path.string(), &m.config, &m.window, &m.record_json);
  m.net = ImapNet(m.config);
  learning::load_model_parameters(path, *m.net, ar);
  return m;
}

}  // namespace imapsim::imap
