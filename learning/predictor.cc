#include "learning/predictor.h"

#include <map>
#include <mutex>

#include "env/core/error.h"
#include "learning/baseline_predictors.h"

namespace imapsim::learning {

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, PredictorFactory, std::less<>> factories;
};

Registry& registry() {
  static Registry* r = [] {
    auto* reg = new Registry;  // never destroyed: controllers may build predictors during exit
    reg->factories.emplace("constant_velocity", [](const PredictorOptions& o) -> std::shared_ptr<Predictor> {
      return std::make_shared<ConstantVelocityPredictor>(o.dt_s);
    });
    reg->factories.emplace("log_replay", [](const PredictorOptions&) -> std::shared_ptr<Predictor> {
      return std::make_shared<LogReplayPredictor>();
    });
    return reg;
  }();
  return *r;
}

}  // namespace

void register_predictor(std::string_view name, PredictorFactory factory) {
  IMAPSIM_CHECK(factory != nullptr, "register_predictor '", name, "' without a factory");
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  r.factories.emplace(std::string(name), factory);
}

std::shared_ptr<Predictor> make_predictor(std::string_view name, const PredictorOptions& options) {
  Registry& r = registry();
  PredictorFactory factory = nullptr;
  {
    std::lock_guard lock(r.mutex);
    if (const auto it = r.factories.find(name); it != r.factories.end()) factory = it->second;
  }
  if (!factory) {
    std::string known;
    for (const std::string& n : predictor_names()) known += (known.empty() ? "" : ", ") + n;
    IMAPSIM_FAIL("unknown predictor '", name, "' (known: ", known, ")");
  }
  return factory(options);
}

std::vector<std::string> predictor_names() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [n, f] : r.factories) names.push_back(n);
  return names;
}

}  // namespace imapsim::learning
