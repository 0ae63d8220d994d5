#pragma once
// The ego planners as Env controllers (receding horizon, DESIGN.md section 5): at every
// `replan_every`-th step the controller builds the planning scene from the world
// (planning_scene_builder.h), plans from the previous plan shifted by the steps it executed
// (warm start), and then applies the plan's first actions. Registered names:
//   ilf_mpc   Algorithm 1 with the IMAP policy as the others' model
//   ibr_mpc   Algorithm 2 with the IMAP policy
//   mpc       the same CEM and reward with a non-interactive prediction: `predictor` is
//             constant_velocity, log_replay or sampp_plan (SAMPP*(plan) given each candidate)
// Parameters (scenario YAML, documented in scenarios/README.md):
//   model, sampp_model       model files, relative to the YAML's folder (defaults, relative to the
//                            working directory: models/imap_map.pt, models/sampp_plan.pt)
//   horizon samples elites iterations cem_iterations replan_every max_agents agent_radius_m
//   reference (route | lane | none), lane_x lane_y, target_heading (reference | none),
//   target_speed_mps, adversarial_target (track id), reward.<term> (RewardWeights' names)
// The controller drives the scenario's ego only. Its CEM is seeded from the reset seed, so an
// episode is reproducible for a seed and torch thread count. stats() reports, for the step it
// last acted on, planned (0/1), plan_time_s, plan_reward, cem_iterations, iterations_to_1pct
// (CEM iterations until the elites' mean reward stays within 1% of its final value),
// predictor_rows and, where it exists, the adversarial target's row in the planning scene.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agents/controller.h"
#include "planners/planner.h"
#include "planners/planner_tables.h"
#include "planners/planner_registration.h"
#include "planners/planning_scene_builder.h"

namespace imapsim {
struct ControllerParams;
}

namespace imapsim::planners {

enum class ReferenceKind { kNone, kRoute, kLane };
enum class HeadingTarget { kNone, kReference };

// What the ego is asked to do (independent of the algorithm, so an evaluation can swap the
// planner and keep the task).
struct PlanningTask {
  ReferenceKind reference = ReferenceKind::kRoute;
  Vec2 lane_point_m;  // scene frame; for kLane
  HeadingTarget heading = HeadingTarget::kReference;
  std::optional<std::int64_t> adversarial_target;  // track id
  // The reference in the scene frame, built by resolve_reference (empty for kNone).
  std::vector<Vec2> reference_m;
};

struct PlannerControllerConfig {
  std::string algorithm = "ilf_mpc";  // ilf_mpc | ibr_mpc | mpc
  std::string predictor = "imap";     // imap | constant_velocity | log_replay | sampp_plan
  std::filesystem::path model, sampp_model;  // resolved
  MpcConfig mpc;                      // horizon, CEM, weights (seed: from reset)
  int iterations = 30;                // ILF: CEM iterations; IBR: outer iterations
  int cem_iterations = 1;             // IBR: CEM iterations per outer iteration
  int replan_every = 1;
  int max_agents = 8;
  double agent_radius_m = 50.0;
  PlanningTask task;
  int drawn_samples = 24;             // CEM samples drawn by overlays()
};

// Parses the registry parameters of controller `name` (ilf_mpc, ibr_mpc or mpc).
PlannerControllerConfig planner_config_from(const std::string& name, const ControllerParams& params);

// Fills task.reference_m for the scenario (route: the ego's logged path from `start_step`;
// lane: lane_chain through lane_point_m). Throws Error naming the task field.
void resolve_reference(PlanningTask& task, const Scenario& scenario, int ego, int start_step);

class PlannerController final : public Controller {
 public:
  explicit PlannerController(PlannerControllerConfig config);

  std::string name() const override { return config_.algorithm; }
  void reset(const WorldView& world, std::span<const int> agents, std::uint64_t seed) override;
  void act(const WorldView& world, std::span<const int> agents, std::span<Action> out) override;
  void stats(std::map<std::string, double>& out) const override;
  void overlays(std::vector<TrajectoryOverlay>& out) const override;

  const PlannerControllerConfig& config() const { return config_; }
  // The last plan (undefined tensors before the first act()).
  const PlanResult& last_plan() const { return plan_; }
  // Every plan's per-iteration elite-mean reward, in order (for convergence figures).
  const std::vector<std::vector<double>>& reward_curves() const { return curves_; }

 private:
  std::unique_ptr<Planner> make_planner(std::uint64_t seed) const;
  PlanningProblem problem(const WorldView& world);

  PlannerControllerConfig config_;
  const PredictorKind* predictor_kind_ = nullptr;  // planner_tables.h, by config_.predictor
  // Built once (its model loaded at construction); rebuilt only for a scene with another step.
  std::shared_ptr<learning::Predictor> predictor_;
  double predictor_dt_s_ = 0.0;
  std::unique_ptr<Planner> planner_;
  std::unique_ptr<PlanningSceneBuilder> builder_;
  int ego_ = -1;
  PlanResult plan_;
  int executed_ = 0;  // actions of plan_ applied so far
  bool planned_now_ = false;
  Se2 plan_frame_;     // planning frame of plan_
  std::vector<std::int64_t> plan_rows_;  // track id per row of plan_
  std::vector<std::vector<double>> curves_;
  std::vector<std::vector<Vec2>> sample_paths_;  // the last plan's drawn CEM samples, scene frame
};

}  // namespace imapsim::planners
