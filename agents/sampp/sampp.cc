#include "agents/sampp/sampp.h"

#include <fstream>
#include <nlohmann/json.hpp>

#include "env/core/error.h"

namespace imapsim::sampp {

namespace fs = std::filesystem;
using nlohmann::json;

std::string sampp_header_json(const SamppConfig& c, const imap::WindowConfig& w, const std::string& record) {
  json j;
  j["format"] = kSamppFormat;
  j["variant"] = std::string(to_string(c.variant));
  j["embed"] = c.embed, j["hidden"] = c.hidden, j["heads"] = c.heads;
  j["history_steps"] = c.history_steps, j["horizon"] = c.horizon;
  j["position_scale_m"] = c.position_scale_m, j["speed_scale_mps"] = c.speed_scale_mps;
  j["size_scale_m"] = c.size_scale_m, j["step_scale_m"] = c.step_scale_m, j["dt_s"] = c.dt_s;
  j["window"] = {{"history_steps", w.history_steps}, {"horizon", w.horizon}, {"max_agents", w.max_agents},
                 {"agent_radius_m", w.agent_radius_m}, {"max_polylines", w.max_polylines},
                 {"points_per_segment", w.points_per_segment}, {"map_radius_m", w.map_radius_m}};
  j["record"] = json::parse(record.empty() ? "{}" : record);
  return j.dump(1);
}

void parse_sampp_header(const std::string& text, const std::string& where, SamppConfig* c,
                        imap::WindowConfig* w, std::string* record) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    IMAPSIM_FAIL(where, ": model header is not JSON: ", e.what());
  }
  auto need = [&](const json& o, const char* key, auto& out, const std::string& prefix) {
    if (!o.is_object() || !o.contains(key)) IMAPSIM_FAIL(where, ": model header lacks '", prefix, key, "'");
    using T = std::decay_t<decltype(out)>;
    const json& v = o.at(key);
    if constexpr (std::is_same_v<T, int>) {
      if (!v.is_number_integer()) IMAPSIM_FAIL(where, ": model header '", prefix, key, "' is not an integer: ", v.dump());
    } else if constexpr (std::is_same_v<T, double>) {
      if (!v.is_number()) IMAPSIM_FAIL(where, ": model header '", prefix, key, "' is not a number: ", v.dump());
    } else {
      if (!v.is_string()) IMAPSIM_FAIL(where, ": model header '", prefix, key, "' is not a string: ", v.dump());
    }
    out = v.get<T>();
  };
  std::string format, variant;
  need(j, "format", format, "");
  if (format != kSamppFormat) IMAPSIM_FAIL(where, ": model format '", format, "', expected '", kSamppFormat, "'");
  need(j, "variant", variant, "");
  const auto v = parse_sampp_variant(variant);
  if (!v) IMAPSIM_FAIL(where, ": unknown SAMPP variant '", variant, "' (known: sampp, sampp_plan)");
  c->variant = *v;
  need(j, "embed", c->embed, ""), need(j, "hidden", c->hidden, ""), need(j, "heads", c->heads, "");
  need(j, "history_steps", c->history_steps, ""), need(j, "horizon", c->horizon, "");
  need(j, "position_scale_m", c->position_scale_m, ""), need(j, "speed_scale_mps", c->speed_scale_mps, "");
  need(j, "size_scale_m", c->size_scale_m, ""), need(j, "step_scale_m", c->step_scale_m, "");
  need(j, "dt_s", c->dt_s, "");
  if (c->hidden <= 0 || c->heads <= 0 || c->hidden % c->heads != 0 || c->embed <= 0 || c->horizon <= 0 ||
      c->history_steps < 0)
    IMAPSIM_FAIL(where, ": model header sizes are inconsistent (embed ", c->embed, ", hidden ", c->hidden,
                 ", heads ", c->heads, ", history_steps ", c->history_steps, ", horizon ", c->horizon, ")");
  if (!j.contains("window")) IMAPSIM_FAIL(where, ": model header lacks 'window'");
  const json& wj = j.at("window");
  need(wj, "history_steps", w->history_steps, "window."), need(wj, "horizon", w->horizon, "window.");
  need(wj, "max_agents", w->max_agents, "window."), need(wj, "agent_radius_m", w->agent_radius_m, "window.");
  need(wj, "max_polylines", w->max_polylines, "window.");
  need(wj, "points_per_segment", w->points_per_segment, "window.");
  need(wj, "map_radius_m", w->map_radius_m, "window.");
  if (record) *record = j.contains("record") ? j.at("record").dump() : "{}";
}

void save_sampp(const fs::path& path, SamppNet& net, const imap::WindowConfig& window, const std::string& record) {
  torch::serialize::OutputArchive ar;
  net->save(ar);
  ar.write("imapsim_header", c10::IValue(sampp_header_json(net->config(), window, record)));
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp";
  try {
    ar.save_to(tmp.string());
  } catch (const c10::Error& e) {
    IMAPSIM_FAIL(path.string(), ": cannot write the model file (", e.what_without_backtrace(), ")");
  }
  fs::rename(tmp, path);
}

namespace {
// Reads the archive and its header string; throws Error naming the file.
std::string read_header(const fs::path& path, torch::serialize::InputArchive& ar) {
  if (!fs::exists(path)) IMAPSIM_FAIL(path.string(), ": model file does not exist");
  try {
    ar.load_from(path.string());
  } catch (const c10::Error& e) {
    IMAPSIM_FAIL(path.string(), ": not a LibTorch archive (", e.what_without_backtrace(), ")");
  }
  c10::IValue header;
  if (!ar.try_read("imapsim_header", header) || !header.isString())
    IMAPSIM_FAIL(path.string(), ": no 'imapsim_header' in the archive: not a SAMPP model file");
  return header.toStringRef();
}
}  // namespace

LoadedSampp load_sampp(const fs::path& path) {
  torch::serialize::InputArchive ar;
  const std::string header = read_header(path, ar);
  LoadedSampp m;
  parse_sampp_header(header, path.string(), &m.config, &m.window, &m.record_json);
  m.net = SamppNet(m.config);
  // Module::load replaces tensors whatever their shape (set_), so compare against the shapes
  // the header's sizes give, or a header/parameter mismatch would only fail later, in forward.
  std::vector<std::pair<std::string, std::vector<int64_t>>> expected;
  for (const auto& p : m.net->named_parameters()) expected.emplace_back(p.key(), p.value().sizes().vec());
  try {
    m.net->load(ar);
  } catch (const c10::Error& e) {
    IMAPSIM_FAIL(path.string(), ": parameters do not match the header's model: ", e.what_without_backtrace());
  }
  for (const auto& [name, shape] : expected) {
    const auto got = m.net->named_parameters()[name].sizes().vec();
    if (got != shape)
      IMAPSIM_FAIL(path.string(), ": parameters do not match the header's model: '", name, "' has shape ",
                   c10::IntArrayRef(got), ", the header's sizes give ", c10::IntArrayRef(shape));
  }
  m.net->eval();
  return m;
}

bool is_sampp_model_file(const fs::path& path) {
  try {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return false;
    torch::serialize::InputArchive ar;
    const json j = json::parse(read_header(path, ar));
    return j.is_object() && j.contains("format") && j.at("format").is_string() &&
           j.at("format").get<std::string>() == kSamppFormat;
  } catch (...) {
    return false;  // a peek: any unreadable file is simply "not a SAMPP model"
  }
}

torch::Tensor forward_scene(SamppNet& net, const imap::SceneTensors& scene, int current) {
  const auto& c = net->config();
  if (!scene.states.defined() || scene.states.dim() != 4 || scene.states.size(3) != 5)
    IMAPSIM_FAIL("SAMPP: scene states must be [B, A, T, 5]");
  const long t = scene.states.size(2);
  if (current < 0 || current >= t) IMAPSIM_FAIL("SAMPP: current step ", current, " outside the scene's ", t, " steps");
  torch::Tensor fut, fut_valid;
  if (c.variant == SamppVariant::kPlan) {
    if (current + c.horizon >= t)
      IMAPSIM_FAIL("SAMPP*(plan): the scene has ", t, " steps; the ego's future needs steps up to ", current + c.horizon);
    fut = scene.states.select(1, 0).narrow(1, current + 1, c.horizon);
    fut_valid = scene.valid.select(1, 0).narrow(1, current + 1, c.horizon);
  }
  return net->forward(scene.states, scene.valid, scene.attr, current, fut, fut_valid);
}

torch::Tensor predict_positions(SamppNet& net, const imap::SceneTensors& scene, int current) {
  torch::NoGradGuard no_grad;
  net->eval();
  auto pos = forward_scene(net, scene, current);
  if (net->config().variant == SamppVariant::kPlan) {
    // The ego's future is this variant's input: report it, not a prediction of it.
    const int h = net->config().horizon;
    auto given = scene.states.select(1, 0).narrow(1, current + 1, h).narrow(-1, 0, 2);
    auto ok = scene.valid.select(1, 0).narrow(1, current + 1, h).unsqueeze(-1) > 0.5;
    pos.select(1, 0).copy_(torch::where(ok, given, pos.select(1, 0)));
  }
  return pos;
}

}  // namespace imapsim::sampp
