#pragma once
// The planner controller's two lookup tables: the predictors (which model file each reads from
// the controller's parameters and how it shapes the planning scene; they are built by name
// through learning's predictor registry) and the planning algorithms (which predictors each
// accepts, how it is built). planner_controller.cc reads them
// instead of repeating a chain of name comparisons at every place a choice depends on them.
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "learning/predictor.h"
#include "planners/planner.h"
#include "planners/planning_scene_builder.h"

namespace imapsim::planners {

struct PlannerControllerConfig;

struct PredictorKind {
  std::string_view name;  // in learning's predictor registry (learning/predictor.h)
  // The controller parameter naming its model file; null for the rule-based predictors.
  std::filesystem::path PlannerControllerConfig::*model = nullptr;
  // Whether it reads the ego's plan from the scene's future slots (SAMPP*(plan)): the planning
  // scene then carries the model's whole horizon of them.
  bool reads_plan_slots = false;
};

// The predictor a planner controller with this config plays against, built through the registry
// (a missing or wrong model file fails here, naming it); dt_s is the scene's step.
std::shared_ptr<learning::Predictor> make_planning_predictor(const PredictorKind& kind,
                                                             const PlannerControllerConfig& config, double dt_s);
// The planning scene's window as the predictor's network was trained on (history, map budget
// and selection); unchanged for the rule-based ones.
void shape_planning_scene(const PredictorKind& kind, const learning::Predictor& predictor,
                          const PlannerControllerConfig& config, SceneBuildOptions& o);

struct AlgorithmKind {
  std::string_view name;
  std::vector<std::string_view> predictors;  // accepted, the default first
  std::unique_ptr<Planner> (*make)(const PlannerControllerConfig& config, const MpcConfig& mpc,
                                   std::shared_ptr<learning::Predictor> predictor);
};

// Every algorithm and predictor, in the order the documentation lists them.
const std::vector<AlgorithmKind>& planning_algorithms();
const std::vector<PredictorKind>& planning_predictors();
// The entry of that name; Error naming the known ones when there is none.
const AlgorithmKind& planning_algorithm(std::string_view name);
const PredictorKind& planning_predictor(std::string_view name);

}  // namespace imapsim::planners
