#pragma once
// Episode configuration: which scene, which agents are driven by which controller, episode
// length, rewards, termination, observations. Read from a scenario YAML (scenarios/*.yaml); the
// keys are documented in scenarios/README.md.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "env/core/data_path.h"  // data_root, resolve_data_path
#include "env/dynamics.h"
#include "env/observation.h"
#include "env/scenario.h"

namespace imapsim {

inline constexpr const char* kLogReplay = "log_replay";

// A controller parameter with the type its YAML gave it: a number (a plain scalar that YAML 1.2's
// core schema reads as an integer or a float, .inf and .nan included), a boolean (true/false in
// any of the schema's spellings) or a string (anything else, and every quoted scalar: "12" in
// quotes is the string "12").
class ParamValue {
 public:
  ParamValue() = default;  // the empty string
  ParamValue(double number) : value_(number) {}
  ParamValue(int number) : value_(static_cast<double>(number)) {}
  ParamValue(bool boolean) : value_(boolean) {}
  ParamValue(std::string text) : value_(std::move(text)) {}
  ParamValue(const char* text) : value_(std::string(text)) {}
  // The value of a plain (unquoted) scalar by the core schema; also how `--set key=value` on
  // the command line is read.
  static ParamValue from_plain_scalar(const std::string& text);

  bool is_number() const { return std::holds_alternative<double>(value_); }
  bool is_bool() const { return std::holds_alternative<bool>(value_); }
  bool is_string() const { return std::holds_alternative<std::string>(value_); }
  double number() const { return std::get<double>(value_); }  // contract: is_number()
  bool boolean() const { return std::get<bool>(value_); }     // contract: is_bool()
  const std::string& string() const { return std::get<std::string>(value_); }  // contract: is_string()
  // For messages: 12, 0.5, true, keep (numbers with the shortest round-trip digits).
  std::string to_string() const;
  friend bool operator==(const ParamValue&, const ParamValue&) = default;

 private:
  std::variant<std::string, double, bool> value_;
};

// A controller name with its parameters, as written in YAML. env/ treats the name as an opaque
// label except kLogReplay, which the engine runs itself (agents placed on their recorded states).
struct ControllerSpec {
  std::string name = kLogReplay;
  std::map<std::string, ParamValue> params;
  // Folder that the controller's relative file parameters (model paths) resolve against: the
  // YAML's folder for specs read from a file; empty (the working directory) for specs built in
  // code from command-line options. See resolve_data_path.
  std::filesystem::path base_dir;
  friend bool operator==(const ControllerSpec&, const ControllerSpec&) = default;
};

struct AgentAssignment {
  ControllerSpec ego{"log_replay", {}, {}};
  ControllerSpec others{"log_replay", {}, {}};
  std::vector<AgentType> others_types{AgentType::kVehicle};
  double others_radius_m = 50.0;   // around the ego at the start step
  ControllerSpec rest{"log_replay", {}, {}};  // every remaining agent
  std::map<std::int64_t, ControllerSpec> overrides;  // by track id
  friend bool operator==(const AgentAssignment&, const AgentAssignment&) = default;
};

// Per-step reward of each simulated agent = sum of weight * term.
struct RewardConfig {
  double progress = 1.0;         // metres advanced along the agent's logged path this step
  double collision = -10.0;      // 1 while overlapping another agent
  double offroad = -5.0;         // 1 while crossing a road edge
  double action_l2 = 0.0;        // accel^2 + yaw_rate^2 of the applied action
  double log_divergence = 0.0;   // metres from the logged position (where the log is valid)
  friend bool operator==(const RewardConfig&, const RewardConfig&) = default;
};

struct TerminationConfig {
  bool on_collision = true;
  bool on_offroad = false;
  friend bool operator==(const TerminationConfig&, const TerminationConfig&) = default;
};

struct EnvConfig {
  std::string name;
  std::string scene;             // data file spec (resolved path)
  int start_step = 10;
  int episode_steps = 80;        // truncated after this many steps or at the end of the log
  bool recenter = true;          // express the scene in the ego frame at the start step
  DynamicsConfig dynamics;
  AgentAssignment agents;
  RewardConfig rewards;
  TerminationConfig termination;
  ObservationConfig observation;
  std::uint64_t seed = 0;        // default seed when reset() gets none

  // Parses a scenario YAML; relative `scene` paths are resolved against the YAML's folder, and a
  // leading "$IMAPSIM_DATA/" against that environment variable (default ../shared/data). Unknown
  // keys are errors naming the file and key.
  static EnvConfig from_file(const std::filesystem::path& yaml_path);
  static EnvConfig from_yaml_string(const std::string& text, const std::filesystem::path& base_dir,
                                    const std::string& source_name);
  // A config that log-replays every agent of a data file.
  static EnvConfig for_data_file(const std::string& scene);
  friend bool operator==(const EnvConfig&, const EnvConfig&) = default;
};

// Whether a path names a scenario YAML (.yaml / .yml) rather than a data file: how the command
// line and the Python package choose between EnvConfig::from_file and for_data_file.
bool is_scenario_yaml(const std::filesystem::path& path);


}  // namespace imapsim
