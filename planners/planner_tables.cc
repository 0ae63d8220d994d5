#include "planners/planner_tables.h"

#include "agents/imap/imap_controller.h"
#include "env/core/error.h"
#include "planners/constant_velocity_predictor.h"
#include "planners/ibr_mpc.h"
#include "planners/ilf_mpc.h"
#include "planners/imap_predictor.h"
#include "planners/log_replay_predictor.h"
#include "planners/planner_controller.h"
#include "planners/sampp_plan_predictor.h"

namespace imapsim::planners {

namespace {

// The window of a trained network: its history and map budget.
template <typename Window>
void take_window(const Window& w, SceneBuildOptions& o) {
  o.history_steps = w.history_steps, o.max_polylines = w.max_polylines;
  o.points_per_segment = w.points_per_segment, o.map_radius_m = w.map_radius_m;
}

std::unique_ptr<Planner> make_ilf(const PlannerControllerConfig& config, const MpcConfig& mpc,
                                  std::shared_ptr<Predictor> predictor) {
  IlfConfig c;
  c.mpc = mpc;
  c.iterations = config.iterations;
  return std::make_unique<IlfMpc>(c, std::move(predictor));
}

std::unique_ptr<Planner> make_ibr(const PlannerControllerConfig& config, const MpcConfig& mpc,
                                  std::shared_ptr<Predictor> predictor) {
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
      {"imap",
       [](const PlannerControllerConfig& c, PredictorModels& m) { m.imap = imap::load_model_cached(c.model); },
       [](const PredictorModels& m, const PlannerControllerConfig&, SceneBuildOptions& o) {
         take_window(m.imap->window, o);
         o.map_selection = m.imap->window.map_selection;
       },
       [](const PredictorModels& m, const MpcConfig&) -> std::shared_ptr<Predictor> {
         return std::make_shared<ImapPredictor>(m.imap->net);
       }},
      {"constant_velocity", nullptr, nullptr,
       [](const PredictorModels&, const MpcConfig& mpc) -> std::shared_ptr<Predictor> {
         return std::make_shared<ConstantVelocityPredictor>(mpc.cem.dynamics.dt_s);
       }},
      {"log_replay", nullptr, nullptr,
       [](const PredictorModels&, const MpcConfig&) -> std::shared_ptr<Predictor> {
         return std::make_shared<LogReplayPredictor>();
       }},
      {"sampp_plan",
       [](const PlannerControllerConfig& c, PredictorModels& m) {
         m.sampp = std::make_shared<const sampp::LoadedSampp>(sampp::load_sampp(c.sampp_model));
       },
       [](const PredictorModels& m, const PlannerControllerConfig& c, SceneBuildOptions& o) {
         take_window(m.sampp->window, o);
         o.future_steps = std::max(c.mpc.horizon, m.sampp->config.horizon);
       },
       [](const PredictorModels& m, const MpcConfig& mpc) -> std::shared_ptr<Predictor> {
         return std::make_shared<SamppPlanPredictor>(m.sampp->net, mpc.cem.dynamics.dt_s);
       }},
  };
  return table;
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
