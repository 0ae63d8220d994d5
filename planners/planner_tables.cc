#include "planners/planner_tables.h"

#include <algorithm>

#include "agents/sampp/sampp_predictor.h"
#include "env/core/error.h"
#include "planners/ibr_mpc.h"
#include "planners/ilf_mpc.h"
#include "planners/planner_controller.h"

namespace imapsim::planners {

namespace {

std::unique_ptr<Planner> make_ilf(const PlannerControllerConfig& config, const MpcConfig& mpc,
                                  std::shared_ptr<learning::Predictor> predictor) {
  IlfConfig c;
  c.mpc = mpc;
  c.iterations = config.iterations;
  return std::make_unique<IlfMpc>(c, std::move(predictor));
}

std::unique_ptr<Planner> make_ibr(const PlannerControllerConfig& config, const MpcConfig& mpc,
                                  std::shared_ptr<learning::Predictor> predictor) {
  IbrConfig c;
  c.mpc = mpc;
  c.outer_iterations = config.iterations;
  c.cem_iterations = config.cem_iterations;
  return std::make_unique<IbrMpc>(c, std::move(predictor));
}

template <typename Kind>
const Kind& find_kind(const std::vector<Kind>& table, std::string_view name, const char* what) {
  for (const Kind& k : table)
    if (k.name == name) return k;
  std::string known;
  for (const Kind& k : table) known += (known.empty() ? "" : ", ") + std::string(k.name);
  IMAPSIM_FAIL("unknown planning ", what, " '", name, "' (known: ", known, ")");
}

}  // namespace

const std::vector<PredictorKind>& planning_predictors() {
  static const std::vector<PredictorKind> table = {
      {"imap", &PlannerControllerConfig::model},
      {"constant_velocity"},
      {"log_replay"},
      {"sampp_plan", &PlannerControllerConfig::sampp_model, /*reads_plan_slots=*/true},
  };
  return table;
}

std::shared_ptr<learning::Predictor> make_planning_predictor(const PredictorKind& kind,
                                                             const PlannerControllerConfig& config, double dt_s) {
  sampp::register_learned_predictors();
  learning::PredictorOptions o;
  if (kind.model) o.model_file = config.*kind.model;
  o.dt_s = dt_s;
  return learning::make_predictor(kind.name, o);
}

void shape_planning_scene(const PredictorKind& kind, const learning::Predictor& predictor,
                          const PlannerControllerConfig& config, SceneBuildOptions& o) {
  const learning::WindowConfig* w = predictor.trained_window();
  if (!w) return;
  o.history_steps = w->history_steps, o.max_polylines = w->max_polylines;
  o.points_per_segment = w->points_per_segment, o.map_radius_m = w->map_radius_m;
  if (kind.reads_plan_slots)
    o.future_steps = std::max(config.mpc.horizon, w->horizon);
  else
    o.map_selection = w->map_selection;
}

const std::vector<AlgorithmKind>& planning_algorithms() {
  // The interactive planners exist to play against the policy: they take the imap predictor
  // only; mpc is the non-interactive baseline with any of them.
  static const std::vector<AlgorithmKind> table = {
      {"ilf_mpc", {"imap"}, make_ilf},
      {"ibr_mpc", {"imap"}, make_ibr},
      {"mpc", {"constant_velocity", "log_replay", "sampp_plan", "imap"}, make_ilf},
  };
  return table;
}

const AlgorithmKind& planning_algorithm(std::string_view name) { return find_kind(planning_algorithms(), name, "algorithm"); }
const PredictorKind& planning_predictor(std::string_view name) { return find_kind(planning_predictors(), name, "predictor"); }

}  // namespace imapsim::planners
