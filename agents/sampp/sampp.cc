#include "agents/sampp/sampp.h"

#include <nlohmann/json.hpp>

#include "learning/model_file.h"
#include "env/core/error.h"

namespace imapsim::sampp {

namespace fs = std::filesystem;
using nlohmann::json;

std::string sampp_header_json(const SamppConfig& c, const learning::WindowConfig& w, const std::string& record) {
  json j;
  j["format"] = kSamppFormat;
  j["variant"] = std::string(to_string(c.variant));
  j["embed"] = c.embed, j["hidden"] = c.hidden, j["heads"] = c.heads;
  j["history_steps"] = c.history_steps, j["horizon"] = c.horizon;
  j["position_scale_m"] = c.position_scale_m, j["speed_scale_mps"] = c.speed_scale_mps;
  j["size_scale_m"] = c.size_scale_m, j["step_scale_m"] = c.step_scale_m, j["dt_s"] = c.dt_s;
  j["window"] = learning::window_header_json(w);
  return learning::finish_header_json(std::move(j), record);
}

void parse_sampp_header(const std::string& text, const std::string& where, SamppConfig* c,
                        learning::WindowConfig* w, std::string* record) {
  const learning::ModelHeaderReader h(text, where);
  h.need_format(kSamppFormat);
  std::string variant;
  h.need("variant", variant);
  const auto v = parse_sampp_variant(variant);
  if (!v) IMAPSIM_FAIL(where, ": unknown SAMPP variant '", variant, "' (known: sampp, sampp_plan)");
  c->variant = *v;
  h.need("embed", c->embed), h.need("hidden", c->hidden), h.need("heads", c->heads);
  h.need("history_steps", c->history_steps), h.need("horizon", c->horizon);
  h.need("position_scale_m", c->position_scale_m), h.need("speed_scale_mps", c->speed_scale_mps);
  h.need("size_scale_m", c->size_scale_m), h.need("step_scale_m", c->step_scale_m);
  h.need("dt_s", c->dt_s);
  if (c->hidden <= 0 || c->heads <= 0 || c->hidden % c->heads != 0 || c->embed <= 0 || c->horizon <= 0 ||
      c->history_steps < 0)
    IMAPSIM_FAIL(where, ": model header sizes are inconsistent (embed ", c->embed, ", hidden ", c->hidden,
                 ", heads ", c->heads, ", history_steps ", c->history_steps, ", horizon ", c->horizon, ")");
  h.window(w);
  if (record) *record = h.record();
}

void save_sampp(const fs::path& path, SamppNet& net, const learning::WindowConfig& window, const std::string& record) {
  learning::save_model_file(path, *net, sampp_header_json(net->config(), window, record));
}

LoadedSampp load_sampp(const fs::path& path) {
  torch::serialize::InputArchive ar;
  const std::string header = learning::read_model_file(path, ar, "a SAMPP");
  LoadedSampp m;
  parse_sampp_header(header, path.string(), &m.config, &m.window, &m.record_json);
  m.net = SamppNet(m.config);
  learning::load_model_parameters(path, *m.net, ar);
  m.net->eval();
  return m;
}

bool is_sampp_model_file(const fs::path& path) {
  try {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return false;
    torch::serialize::InputArchive ar;
    const json j = json::parse(learning::read_model_file(path, ar, "a SAMPP"));
    return j.is_object() && j.contains("format") && j.at("format").is_string() &&
           j.at("format").get<std::string>() == kSamppFormat;
  } catch (...) {
    return false;  // a peek: any unreadable file is simply "not a SAMPP model"
  }
}

torch::Tensor forward_scene(SamppNet& net, const learning::SceneTensors& scene, int current) {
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

torch::Tensor predict_positions(SamppNet& net, const learning::SceneTensors& scene, int current) {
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
