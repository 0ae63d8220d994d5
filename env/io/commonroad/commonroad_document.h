#pragma once
// The parts of a CommonRoad XML file that the reader uses, as read: no checks beyond syntax,
// numbers and the element structure (commonroad_reader.cc fills it, commonroad_xml.cc and
// commonroad_map.cc check and convert it). Internal to imapsim_commonroad.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "env/core/geometry.h"

namespace imapsim::commonroad {

struct LaneletBound {
  bool present = false;
  std::vector<Vec2> points_m;
};

struct Adjacent {
  std::int64_t ref = -1;
  bool same_direction = true;  // drivingDir="same"
};

struct RawLanelet {
  std::int64_t id = -1;
  int line = 0;  // of the <lanelet> tag, for messages (1-based)
  LaneletBound left, right;
  std::vector<std::int64_t> successors, predecessors;
  std::optional<Adjacent> adjacent_left, adjacent_right;
};

// One <initialState> or trajectory <state>: only exact values are recorded states.
struct RawState {
  int line = 0;
  std::optional<std::int64_t> time;
  std::optional<Vec2> position_m;
  std::optional<double> orientation_rad;
  std::optional<double> velocity_mps;
};

enum class ShapeKind : std::uint8_t { kNone, kRectangle, kCircle };

struct RawObstacle {
  std::int64_t id = -1;
  int line = 0;
  bool is_static = false;  // <staticObstacle> (else <dynamicObstacle>)
  std::optional<std::string> type;
  ShapeKind shape = ShapeKind::kNone;
  std::optional<double> length_m, width_m, radius_m;
  std::optional<RawState> initial;
  bool has_trajectory = false;
  std::vector<RawState> trajectory;
};

struct RawDocument {
  std::optional<std::string> version;       // commonRoadVersion
  std::optional<std::string> benchmark_id;  // benchmarkID
  std::optional<double> time_step_s;        // timeStepSize
  std::vector<RawLanelet> lanelets;
  std::vector<RawObstacle> obstacles;
};

}  // namespace imapsim::commonroad
