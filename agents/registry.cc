#include "agents/registry.h"

#include <cmath>
#include <mutex>
#include <sstream>
#include <utility>

#include "agents/constant_velocity.h"
#include "agents/hard_brake.h"
#include "agents/idm.h"
#include "agents/log_replay.h"
#include "env/core/error.h"
#include "env/core/data_path.h"

namespace imapsim {

namespace {

std::string join(const std::vector<std::string>& names) {
  std::ostringstream out;
  for (std::size_t i = 0; i < names.size(); ++i) out << (i ? ", " : "") << names[i];
  return out.str();
}

// The table lives in a function-local static, filled with the built-ins on first use, so no
// translation unit depends on another's static initialisation order.
struct Table {
  std::mutex mutex;
  std::map<std::string, ControllerFactory> factories;
};

Table& table() {
  static Table* t = [] {
    auto* fresh = new Table;  // never destroyed: controllers may be built during static teardown
    fresh->factories["log_replay"] = [](const ControllerParams& p) {
      return std::unique_ptr<Controller>(new LogReplayController(p));
    };
    fresh->factories["constant_velocity"] = [](const ControllerParams& p) {
      return std::unique_ptr<Controller>(new ConstantVelocityController(p));
    };
    fresh->factories["idm"] = [](const ControllerParams& p) {
      return std::unique_ptr<Controller>(new IdmController(p));
    };
    fresh->factories["hard_brake"] = make_hard_brake_controller;
    return fresh;
  }();
  return *t;
}

}  // namespace

ControllerParams& ControllerParams::set(const std::string& name, double value) {
  options.erase(name);
  numbers[name] = value;
  return *this;
}

ControllerParams& ControllerParams::set_option(const std::string& name, const std::string& value) {
  numbers.erase(name);
  options[name] = value;
  return *this;
}

bool ControllerParams::has(const std::string& name) const {
  used_.insert(name);
  return numbers.count(name) != 0 || options.count(name) != 0;
}

double ControllerParams::get(const std::string& name, double default_value) const {
  used_.insert(name);
  if (auto opt = options.find(name); opt != options.end())
    IMAPSIM_FAIL("controller parameter '", name, "' must be a number, got '", opt->second, "'");
  auto it = numbers.find(name);
  if (it == numbers.end()) return default_value;
  if (!std::isfinite(it->second))
    IMAPSIM_FAIL("controller parameter '", name, "' must be finite, got ", it->second);
  return it->second;
}

int ControllerParams::get_int(const std::string& name, int default_value) const {
  const double v = get(name, default_value);
  if (v != std::floor(v) || std::fabs(v) > 1e9)
    IMAPSIM_FAIL("controller parameter '", name, "' must be an integer, got ", v);
  return static_cast<int>(v);
}

bool ControllerParams::get_bool(const std::string& name, bool default_value) const {
  // YAML writes booleans as words; configs that pass them through as options still work.
  if (auto opt = options.find(name); opt != options.end()) {
    used_.insert(name);
    if (opt->second == "true" || opt->second == "True") return true;
    if (opt->second == "false" || opt->second == "False") return false;
    IMAPSIM_FAIL("controller parameter '", name, "' must be true/false or 0/1, got '", opt->second,
                 "'");
  }
  const double v = get(name, default_value ? 1.0 : 0.0);
  if (v != 0.0 && v != 1.0)
    IMAPSIM_FAIL("controller parameter '", name, "' must be true/false or 0/1, got ", v);
  return v != 0.0;
}

std::string ControllerParams::get_option(const std::string& name,
                                         const std::string& default_value) const {
  used_.insert(name);
  if (auto num = numbers.find(name); num != numbers.end())
    IMAPSIM_FAIL("controller parameter '", name, "' must be a string, got ", num->second);
  auto it = options.find(name);
  return it == options.end() ? default_value : it->second;
}

std::filesystem::path ControllerParams::get_path(const std::string& name, const std::string& default_path) const {
  if (!has(name)) return resolve_data_path(default_path, {});
  return resolve_data_path(get_option(name, default_path), base_dir);
}

void ControllerParams::check_all_used(const std::string& controller) const {
  std::vector<std::string> unknown;
  for (const auto& [key, value] : numbers)
    if (!used_.count(key)) unknown.push_back(key);
  for (const auto& [key, value] : options)
    if (!used_.count(key)) unknown.push_back(key);
  if (unknown.empty()) return;
  const std::vector<std::string> known(used_.begin(), used_.end());
  IMAPSIM_FAIL("controller '", controller, "': unknown parameter(s) ", join(unknown),
               "; known parameters: ", known.empty() ? std::string("(none)") : join(known));
}

void register_controller(const std::string& name, ControllerFactory factory) {
  if (name.empty()) IMAPSIM_FAIL("register_controller: empty controller name");
  if (!factory) IMAPSIM_FAIL("register_controller: controller '", name, "' has no factory");
  Table& t = table();
  std::lock_guard lock(t.mutex);
  if (!t.factories.emplace(name, std::move(factory)).second)
    IMAPSIM_FAIL("register_controller: controller '", name, "' is already registered");
}

bool is_known_controller(const std::string& name) {
  Table& t = table();
  std::lock_guard lock(t.mutex);
  return t.factories.count(name) != 0;
}

std::vector<std::string> known_controllers() {
  Table& t = table();
  std::lock_guard lock(t.mutex);
  std::vector<std::string> names;
  for (const auto& [name, factory] : t.factories) names.push_back(name);
  return names;  // std::map keeps them sorted
}

std::unique_ptr<Controller> make_controller(const std::string& name,
                                            const ControllerParams& params) {
  ControllerFactory factory;
  {
    Table& t = table();
    std::lock_guard lock(t.mutex);
    auto it = t.factories.find(name);
    if (it == t.factories.end()) {
      std::vector<std::string> names;
      for (const auto& [known, f] : t.factories) names.push_back(known);
      IMAPSIM_FAIL("unknown controller '", name, "'; known controllers: ", join(names));
    }
    factory = it->second;
  }
  // A fresh copy, so that keys read by an earlier make_controller on the same params do not
  // hide a key this controller ignores.
  ControllerParams fresh;
  fresh.numbers = params.numbers;
  fresh.options = params.options;
  fresh.base_dir = params.base_dir;
  std::unique_ptr<Controller> controller = factory(fresh);
  IMAPSIM_CHECK(controller != nullptr, "factory of controller '", name, "' returned null");
  fresh.check_all_used(name);
  return controller;
}

}  // namespace imapsim
