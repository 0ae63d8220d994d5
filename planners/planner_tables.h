#pragma once
// The planner controller's two lookup tables: the predictors (what each loads from the
// controller's parameters, how it shapes the planning scene, how it is built) and the planning
// algorithms (which predictors each accepts, how it is built). planner_controller.cc reads them
// instead of repeating a chain of name comparisons at every place a choice depends on them.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "agents/imap/model_io.h"
#include "agents/sampp/sampp.h"
#include "planners/planner.h"
#include "planners/planning_scene_builder.h"

namespace imapsim::planners {

struct PlannerControllerConfig;

// The model files a predictor loaded when its controller was built.
struct PredictorModels {
  std::shared_ptr<const imap::LoadedModel> imap;    // the imap predictor
  std::shared_ptr<const sampp::LoadedSampp> sampp;  // the sampp_plan predictor
};

struct PredictorKind {
  std::string_view name;
  // Loads the files it needs (config.model, config.sampp_model) into `models`; may be null.
  void (*load)(const PlannerControllerConfig& config, PredictorModels& models);
  // Sets the planning scene's window to what its network was trained on; may be null.
  void (*shape_scene)(const PredictorModels& models, const PlannerControllerConfig& config, SceneBuildOptions& o);
  std::shared_ptr<Predictor> (*make)(const PredictorModels& models, const MpcConfig& mpc);
};

struct AlgorithmKind {
  std::string_view name;
  std::vector<std::string_view> predictors;  // accepted, the default first
  std::unique_ptr<Planner> (*make)(const PlannerControllerConfig& config, const MpcConfig& mpc,
                                   std::shared_ptr<Predictor> predictor);
};

// Every algorithm and predictor, in the order the documentation lists them.
const std::vector<AlgorithmKind>& planning_algorithms();
const std::vector<PredictorKind>& planning_predictors();
// The entry of that name; Error naming the known ones when there is none.
const AlgorithmKind& planning_algorithm(std::string_view name);
const PredictorKind& planning_predictor(std::string_view name);

}  // namespace imapsim::planners
