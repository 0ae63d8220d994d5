#pragma once
// The immutable description of one recorded scene: agent logs, road graph, traffic lights.
// A Scenario is produced by a loader (env/io) and never changes during an episode; everything
// that changes lives in EnvState (env/env_state.h).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "env/core/geometry.h"
#include "env/road_graph.h"

namespace imapsim {

enum class AgentType : std::uint8_t { kVehicle = 0, kPedestrian = 1, kCyclist = 2, kOther = 3 };
inline constexpr int kNumAgentTypes = 4;
std::string_view to_string(AgentType type);
// Parses "vehicle", "pedestrian", "cyclist" (also "other"/"unset"); nullopt otherwise.
std::optional<AgentType> parse_agent_type(std::string_view name);

// One agent's log. All per-step arrays have Scenario::num_steps entries. Where valid[t] is 0
// the other entries at t are meaningless (WOMD writes -10000 or 0.0001 there) and must never be
// read by anything but the loader.
struct Track {
  std::int64_t id = -1;  // the data's track id (object "id"), or its index when the file has none
  AgentType type = AgentType::kVehicle;
  double length_m = 0.0;
  double width_m = 0.0;
  std::vector<Vec2> position_m;
  std::vector<Vec2> velocity_mps;
  std::vector<double> heading_rad;  // as recorded: not wrapped
  std::vector<std::uint8_t> valid;
  std::optional<Vec2> goal_m;

  bool valid_at(int step) const {
    return step >= 0 && step < static_cast<int>(valid.size()) && valid[step] != 0;
  }
  // True when valid at every step in [first, last].
  bool valid_over(int first, int last) const;
};

enum class SignalState : std::uint8_t {
  kUnknown = 0, kArrowStop, kArrowCaution, kArrowGo, kStop, kCaution, kGo, kFlashingStop,
  kFlashingCaution
};
inline constexpr int kNumSignalStates = 9;
std::string_view to_string(SignalState state);
std::optional<SignalState> parse_signal_state(std::string_view name);

// Traffic light controlling one lane; state per step (kUnknown where unobserved).
struct TrafficLight {
  std::int64_t lane_id = -1;
  Vec2 stop_point_m;
  std::vector<SignalState> state;
};

// Optional WOMD metadata; empty when the source file carries none.
struct ScenarioMetadata {
  std::optional<int> sdc_track_index;
  std::vector<int> tracks_to_predict;
  std::vector<int> objects_of_interest;
};

// How the ego was chosen (see choose_ego in env/scenario.cc for the rule).
enum class EgoRule : std::uint8_t { kSdcTrackIndex, kNearestToCentroid };

struct Scenario {
  std::string name;          // file-level name, e.g. "tfrecord-00000-of-00150_238.json"
  std::string scenario_id;   // WOMD id when present
  std::string source;        // path (and record) it was read from, for messages
  double dt_s = 0.1;
  int num_steps = 0;         // 91 for WOMD train/val, 11 for test-split files
  int current_step = 10;     // WOMD's "current" step: 1.0 s of history before it
  std::vector<Track> tracks;
  RoadGraph road_graph;
  std::vector<TrafficLight> traffic_lights;
  ScenarioMetadata metadata;
  int ego_index = -1;        // index into tracks
  EgoRule ego_rule = EgoRule::kSdcTrackIndex;

  const Track& ego() const { return tracks.at(static_cast<std::size_t>(ego_index)); }
  // Index of the track with this id, or -1.
  int find_track(std::int64_t id) const;
  bool has_future() const { return num_steps > current_step + 1; }
};

// Ego rule: metadata.sdc_track_index when present and valid at the current step; otherwise the
// vehicle valid over the whole log window [0, min(num_steps-1, current_step + 80)] that is nearest
// to the centroid of all vehicles valid at the current step; failing that, the vehicle valid at
// the current step nearest the centroid. Throws Error when no vehicle is valid at current_step.
void choose_ego(Scenario& scenario);

// Applies a rigid transform to every position, velocity, heading, goal, road point and stop
// point (invalid samples are left untouched).
void transform_scenario(Scenario& scenario, const Se2& transform);

// The transform putting the ego at the origin facing +x at `step`.
Se2 ego_frame(const Scenario& scenario, int step);

}  // namespace imapsim
