#pragma once
// `imapsim eval sim-agents`: the Waymo Open Sim Agents Challenge realism meta-metric (2025
// configuration, apps/eval/sim_agents_config.h) of each controller in closed loop. On every scene
// with steps [start, start + 80] in its log, every object valid at the start step is driven by
// the controller for 80 steps (8 s); objects that appear later replay their logs but are not
// scored and take no part in the features, as in WOSAC, where they do not exist. Stochastic
// controllers run `rollouts` times (seeds 0..rollouts-1); deterministic ones run once and count
// `rollouts` times. Scored objects: the SDC and the file's tracks_to_predict, or every simulated
// vehicle where the file names none.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/eval/sim_agents_score.h"
#include "env/scenario.h"

namespace imapsim::apps::eval::sim_agents {

// One table row: a controller name with its parameters. Parsed from the command line's entries:
//   NAME            a registered controller (log_replay, constant_velocity, idm, imap, ...)
//   imap_sample     the imap controller sampling its actions (stochastic)
//   imap=PATH, imap_sample=PATH   with this model file (else the default model)
struct ControllerEntry {
  std::string label;       // e.g. "imap (imap_map)"
  std::string controller;  // registry name
  std::string model;       // imap's model file, empty otherwise
  bool stochastic = false;
};
std::vector<ControllerEntry> parse_controllers(const std::vector<std::string>& entries, const std::string& default_model);

struct SimAgentsConfig {
  std::vector<ControllerEntry> controllers;
  int rollouts = 32;
  int start_step = 10;
  int steps = 80;
  int threads = 1;        // scenes in parallel
  int shard_index = 0, shard_count = 1;
};

// What happened to one scene, independent of the controller.
struct SceneNote {
  std::string scene;
  std::string skipped;        // why the scene was not scored; empty when it was
  std::string evaluated_rule;  // "sdc+tracks_to_predict" or "all_vehicles"
  int evaluated = 0, simulated = 0;
  int signals_exact = 0, signals_by_position = 0, signals_untied = 0;
};

struct ControllerRow {
  ControllerEntry entry;
  std::vector<SceneScore> scenes;  // one per scored scene, in SimAgentsReport::notes order
  long rollouts_run = 0;
  double wall_s = 0.0;             // summed over scenes (CPU-side; threads overlap)
};

struct SimAgentsReport {
  int rollouts = 0, start_step = 0, steps = 0;
  int shard_index = 0, shard_count = 1;
  std::vector<SceneNote> notes;  // every scene of the shard, sorted by name
  std::vector<ControllerRow> rows;
};

// Scenes are sorted by name; a shard keeps the scenes whose position k in that order has
// k % shard_count == shard_index.
SimAgentsReport run_sim_agents(const std::vector<Scenario>& scenes, const SimAgentsConfig& config);

// Per-shard reports merged into the report of their union (the same rows and settings required;
// a scene in two shards is an error).
SimAgentsReport merge_reports(const std::vector<SimAgentsReport>& parts);

nlohmann::json report_json(const SimAgentsReport& report);
// Reads what report_json wrote; `source` names the file in errors.
SimAgentsReport report_from_json(const nlohmann::json& j, const std::string& source);

// Dataset means over scenes with 95% percentile-bootstrap intervals (`resamples` draws of the
// scenes from `seed`, the same draws for every row), the feature likelihoods, and the paired
// difference of each row's meta-metric against each row named in `compare_to`.
struct TableOptions {
  int resamples = 1000;
  std::uint64_t seed = 0;
  std::vector<std::string> compare_to;  // row labels; empty: constant_velocity and idm if present
};
nlohmann::json table_json(const SimAgentsReport& report, const TableOptions& options);
// The text table of what table_json computed for `report`.
std::string format_table(const SimAgentsReport& report, const nlohmann::json& table);

}  // namespace imapsim::apps::eval::sim_agents
