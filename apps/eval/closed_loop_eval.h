#pragma once
// `imapsim eval closed-loop`: how a controller drives real traffic for 8 s. On every recorded
// scene with the whole episode in its log, one controller drives the ego and every vehicle within
// radius_m of it at the start step, everyone else replays the log; collisions and offroad do not
// terminate anyone. Per controller: the share of its vehicles that collide (with anyone) or cross
// a road edge at some step, events already there at the start excepted (a pair overlapping at
// the first state, a vehicle offroad at the first state), and their ADE and FDE over the episode
// against the log (vehicles valid in the log at the first and the last step).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "env/scenario.h"

namespace imapsim::apps::eval {

struct ClosedLoopConfig {
  std::vector<std::string> controllers{"imap", "idm", "constant_velocity"};
  std::string model;       // the imap controller's model file
  int start_step = 10;
  int steps = 80;          // 8 s
  double radius_m = 50.0;
  std::uint64_t seed = 0;
};

struct ClosedLoopRow {
  std::string controller;
  int scenes = 0;
  long vehicles = 0;        // controlled vehicles, summed over scenes
  long collided = 0, offroad = 0;
  // Of the collided, those with a log-replayed agent among their new collision partners: the
  // replayed agents cannot react, so these are the collisions a controller can only avoid by
  // driving like the log.
  long collided_with_replayed = 0;
  long scored = 0;          // of them, valid in the log at the first and last step
  double ade_m = 0.0, fde_m = 0.0;  // means over the scored vehicles
  double wall_s = 0.0;
  double collision_rate() const { return vehicles ? static_cast<double>(collided) / vehicles : 0.0; }
  double offroad_rate() const { return vehicles ? static_cast<double>(offroad) / vehicles : 0.0; }
  double replayed_collision_rate() const { return vehicles ? static_cast<double>(collided_with_replayed) / vehicles : 0.0; }
};

struct ClosedLoopReport {
  std::vector<ClosedLoopRow> rows;
  int scenes_read = 0, scenes_used = 0;
  nlohmann::json episodes = nlohmann::json::array();  // per (controller, scene)
};

// Scenes too short for the episode (WOMD test-split files) are skipped and counted.
ClosedLoopReport run_closed_loop(const std::vector<Scenario>& scenes, const ClosedLoopConfig& config);

std::string format_closed_loop(const ClosedLoopReport& report, const ClosedLoopConfig& config);
nlohmann::json closed_loop_json(const ClosedLoopReport& report, const ClosedLoopConfig& config);

}  // namespace imapsim::apps::eval
