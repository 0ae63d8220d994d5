#pragma once
// Controllers chosen by name: the scenario YAML names a controller and gives it parameters;
// make_controller builds it. The built-in controllers (log_replay, constant_velocity, idm, hard_brake) are
// always known; other libraries (agents/imap, planners) add theirs by calling
// register_controller from an explicit setup function (no static-initialisation tricks).
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "agents/controller.h"

namespace imapsim {

// Parameters of one controller as written in the scenario YAML: numbers and string options.
// Every getter records the key it read, so that after construction check_all_used can report
// keys nobody asked for (typically a typo). Getters are const (factories receive a const
// reference) and record into a mutable set: one ControllerParams must not be read from two
// threads at once.
struct ControllerParams {
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> options;
  // Folder that relative file parameters resolve against (ControllerSpec::base_dir: the YAML's
  // folder; empty: the working directory).
  std::filesystem::path base_dir;

  // Builder helpers for code and tests: params.set("time_headway_s", 1.2).
  ControllerParams& set(const std::string& name, double value);
  ControllerParams& set_option(const std::string& name, const std::string& value);

  // True when `name` was given (as a number or an option); marks it used.
  bool has(const std::string& name) const;
  // The number `name`, or default_value when absent. Throws Error when `name` was given as a
  // string option, or is not finite.
  double get(const std::string& name, double default_value) const;
  // Like get, but the value must be an integer (3.0 is fine, 3.5 throws).
  int get_int(const std::string& name, int default_value) const;
  // Like get, but the value must be 0 or 1, or the option "true"/"false" (YAML's spelling).
  bool get_bool(const std::string& name, bool default_value) const;
  // The string option `name`, or default_value. Throws Error when it was given as a number.
  std::string get_option(const std::string& name, const std::string& default_value) const;
  // The file path `name` resolved by resolve_data_path against base_dir, or default_path
  // resolved against the working directory when `name` was not given (built-in defaults such
  // as models/imap_map.pt name files of the repository, which the CLI runs from).
  std::filesystem::path get_path(const std::string& name, const std::string& default_path) const;

  // Throws Error naming `controller`, every key that no getter read, and the keys that were
  // read (the known ones). Does nothing when every key was used.
  void check_all_used(const std::string& controller) const;

 private:
  mutable std::set<std::string> used_;
};

using ControllerFactory = std::function<std::unique_ptr<Controller>(const ControllerParams&)>;

// Adds a controller to the table. Throws Error when `name` is empty or already registered (a
// second registration is a bug: two libraries disagreeing on a name). Thread-safe.
void register_controller(const std::string& name, ControllerFactory factory);

// True when `name` is in the table.
bool is_known_controller(const std::string& name);

// Builds the controller `name` with `params`, then checks that every parameter was used.
// Throws Error listing the known names when `name` is unknown, and Error listing unknown and
// known keys when a parameter was not read by the controller.
std::unique_ptr<Controller> make_controller(const std::string& name,
                                            const ControllerParams& params = {});

// Every registered name, sorted.
std::vector<std::string> known_controllers();

}  // namespace imapsim
