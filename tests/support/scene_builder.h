#pragma once
// Builds small synthetic Scenarios in code for unit tests: a straight road along +x with lanes,
// road edges at both sides, and vehicles driving along it at constant speed.
#include <cstdint>

#include "env/scenario.h"

namespace imapsim::testing {

struct StraightRoad {
  int lanes = 2;
  double lane_width_m = 3.7;
  double length_m = 400.0;
  double x0_m = -100.0;
  double point_spacing_m = 2.0;
};

// Lane centres at y = 0, lane_width, 2*lane_width, ...; road edges half a lane outside.
RoadGraph straight_road(const StraightRoad& road = {});

// Vehicle driving along +x (log of num_steps at dt 0.1 s) from (x, y) at constant speed.
Track straight_track(std::int64_t id, double x_m, double y_m, double speed_mps, int num_steps = 91,
                     AgentType type = AgentType::kVehicle);

// A scenario with the straight road and the given tracks; the first track is the ego.
Scenario scenario_with(std::vector<Track> tracks, const StraightRoad& road = {});

// A typical test scene: ego at the origin at 10 m/s plus `others` vehicles around it on both
// lanes, deterministic.
Scenario busy_road_scenario(int others = 6);

}  // namespace imapsim::testing
