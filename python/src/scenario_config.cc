#include "python/src/scenario_config.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "env/core/error.h"

namespace imapsim::python {

namespace fs = std::filesystem;

namespace {

// Objects merge key by key; everything else (scalars, sequences, null) replaces.
void merge_into(YAML::Node target, const YAML::Node& patch) {
  for (const auto& kv : patch) {
    const std::string key = kv.first.as<std::string>();
    YAML::Node existing = target[key];
    if (kv.second.IsMap() && existing.IsDefined() && existing.IsMap())
      merge_into(existing, kv.second);
    else
      target[key] = YAML::Clone(kv.second);
  }
}

YAML::Node parse(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    IMAPSIM_FAIL(source, ": invalid YAML at line ", e.mark.line + 1, ": ", e.msg);
  }
}

}  // namespace

EnvConfig load_config(const std::string& scenario, const std::string& overrides_json) {
  const fs::path path(scenario);
  std::error_code ec;
  if (!fs::exists(path, ec) && scenario.find(':') == std::string::npos && scenario.find('@') == std::string::npos)
    IMAPSIM_FAIL(scenario, ": no such scenario file (working directory ", fs::current_path().string(), ")");
  YAML::Node root;
  fs::path base_dir;
  std::string source = scenario;
  if (is_scenario_yaml(path)) {
    std::ifstream in(path);
    if (!in) IMAPSIM_FAIL(scenario, ": cannot read");
    std::stringstream text;
    text << in.rdbuf();
    root = parse(text.str(), scenario);
    if (!root.IsMap()) IMAPSIM_FAIL(scenario, ": a scenario file must be a YAML mapping");
    base_dir = path.parent_path();
  } else {
    // A data file: the same config as `imapsim run FILE` (EnvConfig::for_data_file).
    root = YAML::Node(YAML::NodeType::Map);
    root["name"] = path.filename().string();
    root["scene"] = fs::absolute(path).string();
    base_dir = fs::current_path();
  }
  if (!overrides_json.empty()) {
    const YAML::Node patch = parse(overrides_json, "overrides");
    if (!patch.IsNull()) {
      if (!patch.IsMap()) IMAPSIM_FAIL("overrides must be a mapping of scenario keys");
      merge_into(root, patch);
      source += " (with overrides)";
    }
  }
  YAML::Emitter out;
  out << root;
  return EnvConfig::from_yaml_string(out.c_str(), base_dir, source);
}

}  // namespace imapsim::python
