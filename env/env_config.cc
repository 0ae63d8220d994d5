#include "env/env_config.h"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <regex>
#include <fstream>
#include <set>
#include <sstream>

#include "env/core/error.h"

namespace imapsim {

namespace fs = std::filesystem;

namespace {

// A scalar's value with its YAML type: quoted (and !!str-tagged) scalars are strings, plain ones
// follow the core schema (ParamValue::from_plain_scalar).
ParamValue typed_scalar(const YAML::Node& node) {
  const std::string& tag = node.Tag();
  const bool quoted_or_str = tag == "!" || tag == "tag:yaml.org,2002:str";
  return quoted_or_str ? ParamValue(node.Scalar()) : ParamValue::from_plain_scalar(node.Scalar());
}

// Walks a YAML mapping and rejects keys nobody read, so a typo is an error, not a silent default.
class Section {
 public:
  // An absent or empty (null) section reads as all defaults.
  Section(const YAML::Node& node, std::string path, const std::string& source)
      : node_(present(node) ? node : YAML::Node(YAML::NodeType::Undefined)), path_(std::move(path)), source_(source) {
    if (present(node_) && !node_.IsMap()) fail("must be a mapping");
  }
  static bool present(const YAML::Node& n) { return n.IsDefined() && !n.IsNull(); }
  ~Section() = default;

  bool has(const std::string& key) {
    seen_.insert(key);
    return present(node_) && present(node_[key]);
  }
  YAML::Node raw(const std::string& key) {
    seen_.insert(key);
    return has(key) ? YAML::Node(node_[key]) : YAML::Node(YAML::NodeType::Undefined);
  }
  template <typename T>
  void read(const std::string& key, T& value) {
    if (!has(key)) return;
    value = as<T>(node_[key], key);
  }
  void read_finite(const std::string& key, double& value) {
    read(key, value);
    if (!std::isfinite(value)) fail(key + " must be a finite number");
  }
  Section sub(const std::string& key) { return Section(raw(key), join(key), source_); }
  void finish() const {
    if (!present(node_)) return;
    for (const auto& kv : node_) {
      const auto key = kv.first.as<std::string>();
      if (!seen_.count(key)) {
        std::string known;
        for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
        fail("unknown key '" + key + "' (known: " + known + ")");
      }
    }
  }
  template <typename T>
  T as(const YAML::Node& n, const std::string& key) const {
    try {
      if constexpr (std::is_same_v<T, int>) {
        const double d = n.as<double>();
        if (d != std::floor(d)) fail(key + " must be an integer, got " + n.as<std::string>());
        return static_cast<int>(d);
      } else {
        return n.as<T>();
      }
    } catch (const YAML::Exception&) {
      fail(key + ": cannot read '" + (n.IsScalar() ? n.as<std::string>() : std::string("<non-scalar>")) +
           "' as the expected type");
    }
  }
  [[noreturn]] void fail(const std::string& what) const {
    IMAPSIM_FAIL(source_, ": ", path_.empty() ? "" : path_ + ": ", what);
  }
  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& source() const { return source_; }

 private:
  const YAML::Node node_;  // const: operator[] on a missing key must not insert it
  std::string path_;
  const std::string& source_;
  std::set<std::string> seen_;
};

ControllerSpec read_controller(const YAML::Node& node, const std::string& path, const std::string& source,
                               const fs::path& base_dir) {
  ControllerSpec spec;
  // Absolute, so that a model path keeps pointing at the same file if the working directory
  // changes between parsing and building the controller.
  spec.base_dir = fs::absolute(base_dir.empty() ? fs::current_path() : base_dir).lexically_normal();
  if (!Section::present(node)) return spec;
  if (node.IsScalar()) {
    spec.name = node.as<std::string>();
    return spec;
  }
  Section s(node, path, source);
  s.read("controller", spec.name);
  if (s.has("params")) {
    const YAML::Node params = s.raw("params");
    if (!params.IsMap()) s.fail("params must be a mapping");
    // One level of nesting is flattened with a dot ({reward: {lane: 1}} -> "reward.lane"), so
    // a planner's reward weights read as a block in YAML and as plain keys in ControllerParams.
    for (const auto& kv : params) {
      const std::string key = kv.first.as<std::string>();
      if (kv.second.IsMap()) {
        for (const auto& inner : kv.second) {
          const std::string sub = key + "." + inner.first.as<std::string>();
          if (!inner.second.IsScalar()) s.fail("params." + sub + " must be a scalar");
          spec.params[sub] = typed_scalar(inner.second);
        }
        continue;
      }
      if (!kv.second.IsScalar()) s.fail("params." + key + " must be a scalar or a mapping of scalars");
      spec.params[key] = typed_scalar(kv.second);
    }
  }
  s.finish();
  if (spec.name.empty()) s.fail("controller must not be empty");
  return spec;
}

}  // namespace

ParamValue ParamValue::from_plain_scalar(const std::string& text) {
  // YAML 1.2 core schema (https://yaml.org/spec/1.2.2/#1032-tag-resolution), written out here
  // because yaml-cpp leaves plain scalars untyped.
  static const std::regex boolean_true("true|True|TRUE"), boolean_false("false|False|FALSE");
  static const std::regex decimal_int("[-+]?[0-9]+"), octal_int("0o[0-7]+"), hex_int("0x[0-9a-fA-F]+");
  static const std::regex decimal_float("[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?");
  static const std::regex infinity("([-+]?)\\.(inf|Inf|INF)"), not_a_number("\\.(nan|NaN|NAN)");
  std::smatch m;
  if (std::regex_match(text, boolean_true)) return ParamValue(true);
  if (std::regex_match(text, boolean_false)) return ParamValue(false);
  if (std::regex_match(text, octal_int)) return ParamValue(static_cast<double>(std::stoull(text.substr(2), nullptr, 8)));
  if (std::regex_match(text, hex_int)) return ParamValue(static_cast<double>(std::stoull(text.substr(2), nullptr, 16)));
  if (std::regex_match(text, decimal_int) || std::regex_match(text, decimal_float))
    return ParamValue(std::strtod(text.c_str(), nullptr));
  if (std::regex_match(text, m, infinity))
    return ParamValue(m[1] == "-" ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity());
  if (std::regex_match(text, not_a_number)) return ParamValue(std::numeric_limits<double>::quiet_NaN());
  return ParamValue(text);
}

std::string ParamValue::to_string() const {
  if (is_bool()) return boolean() ? "true" : "false";
  if (is_string()) return string();
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, number());
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}


EnvConfig EnvConfig::from_file(const fs::path& yaml_path) {
  std::ifstream in(yaml_path);
  if (!in) IMAPSIM_FAIL(yaml_path.string(), ": cannot open scenario file");
  std::stringstream text;
  text << in.rdbuf();
  return from_yaml_string(text.str(), yaml_path.parent_path(), yaml_path.string());
}

EnvConfig EnvConfig::from_yaml_string(const std::string& text, const fs::path& base_dir,
                                      const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    IMAPSIM_FAIL(source, ": invalid YAML at line ", e.mark.line + 1, ", column ", e.mark.column + 1, ": ", e.msg);
  }
  if (!root.IsMap()) IMAPSIM_FAIL(source, ": a scenario file must be a YAML mapping");

  EnvConfig c;
  Section s(root, "", source);
  s.read("name", c.name);
  if (!s.has("scene")) s.fail("missing required key 'scene' (the WOMD data file)");
  c.scene = resolve_data_path(s.as<std::string>(root["scene"], "scene"), base_dir).string();
  s.read("start_step", c.start_step);
  s.read("episode_steps", c.episode_steps);
  s.read("recenter", c.recenter);
  if (s.has("seed")) c.seed = s.as<std::uint64_t>(root["seed"], "seed");
  if (c.start_step < 0) s.fail("start_step must be >= 0, got " + std::to_string(c.start_step));
  if (c.episode_steps < 1) s.fail("episode_steps must be >= 1, got " + std::to_string(c.episode_steps));

  {
    Section d = s.sub("dynamics");
    d.read_finite("dt_s", c.dynamics.dt_s);
    d.read_finite("max_accel_mps2", c.dynamics.max_accel_mps2);
    d.read_finite("max_yaw_rate_radps", c.dynamics.max_yaw_rate_radps);
    d.finish();
    if (c.dynamics.dt_s <= 0 || c.dynamics.max_accel_mps2 <= 0 || c.dynamics.max_yaw_rate_radps <= 0)
      d.fail("dt_s, max_accel_mps2 and max_yaw_rate_radps must be positive");
  }
  {
    Section a = s.sub("agents");
    c.agents.ego = read_controller(a.raw("ego"), a.join("ego"), source, base_dir);
    c.agents.rest = read_controller(a.raw("rest"), a.join("rest"), source, base_dir);
    if (a.has("others")) {
      const YAML::Node others = a.raw("others");
      if (others.IsScalar()) {
        c.agents.others.name = others.as<std::string>();
      } else {
        Section o(others, a.join("others"), source);
        o.read("controller", c.agents.others.name);
        o.read_finite("radius_m", c.agents.others_radius_m);
        if (o.has("types")) {
          c.agents.others_types.clear();
          for (const auto& t : o.raw("types")) {
            const auto type = parse_agent_type(t.as<std::string>());
            if (!type) o.fail("types: unknown agent type '" + t.as<std::string>() + "' (known: vehicle, pedestrian, cyclist)");
            c.agents.others_types.push_back(*type);
          }
        }
        if (o.has("params")) {
          YAML::Node wrapper;
          wrapper["controller"] = c.agents.others.name;
          wrapper["params"] = o.raw("params");
          c.agents.others = read_controller(wrapper, a.join("others"), source, base_dir);
        }
        o.finish();
      }
    }
    if (a.has("overrides")) {
      const YAML::Node list = a.raw("overrides");
      if (!list.IsSequence()) a.fail("overrides must be a list of {id, controller, params}");
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string path = a.join("overrides[" + std::to_string(i) + "]");
        if (!list[i].IsMap() || !list[i]["id"]) IMAPSIM_FAIL(source, ": ", path, ": needs an 'id'");
        const auto id = Section(YAML::Node(), path, source).as<std::int64_t>(list[i]["id"], "id");
        YAML::Node rest = YAML::Clone(list[i]);
        rest.remove("id");
        c.agents.overrides[id] = read_controller(rest, path, source, base_dir);
      }
    }
    a.finish();
  }
  {
    Section r = s.sub("rewards");
    r.read_finite("progress", c.rewards.progress);
    r.read_finite("collision", c.rewards.collision);
    r.read_finite("offroad", c.rewards.offroad);
    r.read_finite("action_l2", c.rewards.action_l2);
    r.read_finite("log_divergence", c.rewards.log_divergence);
    r.finish();
  }
  {
    Section t = s.sub("termination");
    t.read("collision", c.termination.on_collision);
    t.read("offroad", c.termination.on_offroad);
    t.finish();
  }
  {
    Section o = s.sub("observation");
    o.read("max_agents", c.observation.max_agents);
    o.read_finite("agent_radius_m", c.observation.agent_radius_m);
    o.read("max_road_points", c.observation.max_road_points);
    o.read_finite("road_radius_m", c.observation.road_radius_m);
    o.read("lidar_rays", c.observation.lidar_rays);
    o.read_finite("lidar_range_m", c.observation.lidar_range_m);
    o.finish();
    if (c.observation.max_agents < 0 || c.observation.max_road_points < 0 || c.observation.lidar_rays < 0)
      o.fail("sizes must be >= 0");
  }
  s.finish();
  return c;
}

EnvConfig EnvConfig::for_data_file(const std::string& scene) {
  EnvConfig c;
  c.name = fs::path(scene).filename().string();
  c.scene = scene;
  return c;
}

bool is_scenario_yaml(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  return ext == ".yaml" || ext == ".yml";
}

}  // namespace imapsim
