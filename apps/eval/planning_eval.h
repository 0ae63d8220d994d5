#pragma once
// `imapsim eval planning`: closed-loop planning episodes for every (scenario, planner, world,
// seed) and the planner benchmark table (issue #5). The planner is what the ego uses to predict
// the others (ilf, ibr: the IMAP policy, interactive; cv, log, sampp_plan: the same CEM and
// reward with a non-interactive prediction); the world is what actually drives the other
// agents in closed loop (imap: the +Map policy, idm, log: log replay). The task and the
// planner's budget come from each scenario YAML's ego parameters, so every planner is run at
// the same settings.
//
// Task success: a lane-change task (reference: lane) succeeds when the ego has been centred in
// the target lane (within lane_tolerance_m of its centre line and heading_tolerance_rad of its
// direction) at some step and never collided; a route task (reference: route) succeeds when
// the ego neither collided nor left the road and covered at least route_progress of the
// logged progress over the same steps.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace imapsim::apps::eval {

struct PlanningEvalConfig {
  std::vector<std::string> scenarios;  // YAML files
  std::vector<std::string> planners{"ilf", "ibr", "cv", "log", "sampp_plan"};
  std::vector<std::string> worlds{"imap", "idm", "log"};
  int seeds = 1;
  std::uint64_t first_seed = 0;
  int steps = -1;  // > 0: episode length override
  std::string world_model = "models/imap_map.pt";  // the imap world's model when a YAML names none
  // Ego parameters set on every scenario (e.g. a common budget: samples, iterations,
  // replan_every), after the YAML's.
  std::map<std::string, std::string> ego_params;
  double lane_tolerance_m = 0.75;
  double heading_tolerance_rad = 0.2;
  double route_progress = 0.8;
  // Scenarios with an adversarial target are also run with the adversarial weight at 0, so
  // the target's speed can be compared with and without the adversarial term.
  bool adversarial_control = true;
  // Episodes are numbered in the order run_planning_episodes enumerates them; a shard runs those
  // whose number k has k % shard_count == shard_index (the ranks of a distributed run).
  int shard_index = 0, shard_count = 1;
  int jobs = 1;  // episodes run at once (threads)
};

struct EpisodeOutcome {
  int index = 0;  // position in the enumeration of every episode (see PlanningEvalConfig)
  std::string scenario, planner, world, task;  // task: lane_change | route | none
  std::uint64_t seed = 0;
  bool adversarial_control = false;  // the run with the adversarial weight at 0
  bool success = false, collided = false, offroad = false;
  double min_distance_m = 0.0;  // ego to the nearest other over the episode (metrics.h)
  double ego_return = 0.0;      // sum of the ego's env reward (scenario YAML weights)
  int steps = 0;
  std::vector<double> plan_times_s, iterations_to_1pct;
  std::vector<std::vector<double>> reward_curves;  // per plan: CEM elite-mean reward per iteration
  std::optional<double> target_mean_speed_mps;     // adversarial target over the episode
  double wall_s = 0.0;
};

struct PlanningRow {
  std::string planner, world;
  int episodes = 0;
  double success_rate = 0, collision_rate = 0, offroad_rate = 0;
  double min_distance_median_m = 0, mean_return = 0;
  double plan_time_median_s = 0, plan_time_p95_s = 0;
  double iterations_to_1pct_median = 0;
  long plans = 0;
  // Adversarial scenarios only: the target's mean speed with the adversarial term, and in the
  // control runs without it (NaN when none).
  double target_speed_mps = 0, target_speed_control_mps = 0;
};

// Runs every episode, calling `log` with one line per finished episode.
std::vector<EpisodeOutcome> run_planning_episodes(const PlanningEvalConfig& config,
                                                  const std::function<void(const std::string&)>& log = {});
// The same, but the episodes in `finished` (an earlier, interrupted run's: planning_journal.h)
// are not run again: their outcomes are returned as given, and each must be the episode its
// index names in this enumeration (Error otherwise). `on_episode` sees every newly finished
// episode, one at a time.
std::vector<EpisodeOutcome> run_planning_episodes(const PlanningEvalConfig& config,
                                                  const std::vector<EpisodeOutcome>& finished,
                                                  const std::function<void(const EpisodeOutcome&)>& on_episode,
                                                  const std::function<void(const std::string&)>& log = {});
std::vector<PlanningRow> summarise(const PlanningEvalConfig& config, const std::vector<EpisodeOutcome>& outcomes);
std::string format_planning_table(const std::vector<PlanningRow>& rows);
// The task-success thresholds of the config (in the table's JSON and the journal's fingerprint).
nlohmann::json success_rule_json(const PlanningEvalConfig& config);
nlohmann::json planning_json(const PlanningEvalConfig& config, const std::vector<PlanningRow>& rows,
                             const std::vector<EpisodeOutcome>& outcomes);

// One episode, every field (for sending it between ranks), and back; `where` names the source in
// errors. merge_outcomes orders the episodes of several shards by index and checks that none is
// missing or repeated.
nlohmann::json outcome_json(const EpisodeOutcome& o);
EpisodeOutcome outcome_from_json(const nlohmann::json& j, const std::string& where);
std::vector<EpisodeOutcome> merge_outcomes(std::vector<std::vector<EpisodeOutcome>> shards);

// The ego controller spec of a planner key (ilf -> ilf_mpc; cv -> mpc with predictor
// constant_velocity, ...); Error for an unknown key.
std::pair<std::string, std::string> planner_controller(const std::string& key);

}  // namespace imapsim::apps::eval
