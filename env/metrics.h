#pragma once
// Episode metrics against the log: ADE/FDE of the ego and of the "others" evaluation set,
// collisions, offroad, minimum distance and progress.
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "env/env_state.h"
#include "env/scenario.h"

namespace imapsim {

inline constexpr double kNotApplicable = std::numeric_limits<double>::quiet_NaN();

struct MetricsSelection {
  int ego_index = -1;
  std::vector<int> others;               // evaluation set (track indices), ego excluded
  std::vector<std::uint8_t> simulated;   // per track: driven by a controller, not replayed
  std::vector<double> ego_nearest_m;     // per history state: ego's box distance to the nearest agent
};

struct EpisodeMetrics {
  std::string scenario;
  int steps = 0;          // steps taken (history size - 1)
  int agents = 0;         // simulated agents at the start
  int tracks = 0;
  int others = 0;         // size of the others evaluation set
  double ade_ego = kNotApplicable;     // metres; NaN when not applicable
  double fde_ego = kNotApplicable;
  double ade_others = kNotApplicable;  // mean over others of each agent's ADE
  double fde_others = kNotApplicable;
  int collisions = 0;                  // distinct agent pairs that overlapped at some step
  int collisions_involving_simulated = 0;
  bool ego_collided = false;
  bool offroad_defined = true;         // false when the scene has no road edges (e.g. Lyft)
  int offroad = 0;                     // simulated agents that crossed a road edge at some step
  bool ego_offroad = false;
  double collision_rate = kNotApplicable;  // fraction of simulated agents that collided
  double offroad_rate = kNotApplicable;
  double min_distance_ego_m = kNotApplicable;
  double progress_ego_m = kNotApplicable;      // arc length along the ego's logged path
  double progress_ratio_ego = kNotApplicable;  // progress / logged progress over the same steps
  std::vector<std::pair<std::int64_t, std::int64_t>> collision_pair_ids;  // sorted, by track id
};

EpisodeMetrics compute_metrics(const Scenario& scenario, std::span<const EnvState> history,
                               const MetricsSelection& selection);

// Per-agent displacement errors over a history: mean and final error where both the log and the
// simulation have the agent (NaN when never both).
std::pair<double, double> displacement_errors(const Scenario& scenario, std::span<const EnvState> history, int index);

// Arc-length progress along a track's logged path from step `first`, by projecting `p`.
class LoggedPath {
 public:
  LoggedPath(const Track& track, int first_step);
  bool empty() const { return points_.size() < 2; }
  // Arc length of the projection of p, searched in a window around segment `hint` (the previous
  // answer's segment, 0 at the start), which it updates. The hint is the caller's state, so one
  // path serves many episodes at once.
  double progress(Vec2 p, int& hint) const;
  double length_until(int step) const;  // logged arc length from first_step to step
 private:
  std::vector<Vec2> points_;
  std::vector<double> arc_;
  std::vector<int> steps_;
};

}  // namespace imapsim
