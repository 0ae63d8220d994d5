#include "env/scenario.h"

#include <array>
#include <limits>

#include "env/core/error.h"

namespace imapsim {

namespace {
constexpr std::array<std::string_view, kNumAgentTypes> kAgentTypeNames = {"vehicle", "pedestrian",
                                                                          "cyclist", "other"};
constexpr std::array<std::string_view, kNumSignalStates> kSignalNames = {
    "unknown", "arrow_stop", "arrow_caution", "arrow_go", "stop",
    "caution", "go",         "flashing_stop", "flashing_caution"};
}  // namespace

std::string_view to_string(AgentType type) { return kAgentTypeNames.at(static_cast<int>(type)); }

std::optional<AgentType> parse_agent_type(std::string_view name) {
  for (int i = 0; i < kNumAgentTypes; ++i)
    if (kAgentTypeNames[i] == name) return static_cast<AgentType>(i);
  if (name == "unset") return AgentType::kOther;
  return std::nullopt;
}

std::string_view to_string(SignalState state) { return kSignalNames.at(static_cast<int>(state)); }

std::optional<SignalState> parse_signal_state(std::string_view name) {
  for (int i = 0; i < kNumSignalStates; ++i)
    if (kSignalNames[i] == name) return static_cast<SignalState>(i);
  return std::nullopt;
}

bool Track::valid_over(int first, int last) const {
  if (first < 0 || last >= static_cast<int>(valid.size()) || first > last) return false;
  for (int t = first; t <= last; ++t)
    if (!valid[t]) return false;
  return true;
}

int Scenario::find_track(std::int64_t id) const {
  for (int i = 0; i < static_cast<int>(tracks.size()); ++i)
    if (tracks[i].id == id) return i;
  return -1;
}

void choose_ego(Scenario& s) {
  const int now = s.current_step;
  if (s.metadata.sdc_track_index) {
    const int i = *s.metadata.sdc_track_index;
    if (i < 0 || i >= static_cast<int>(s.tracks.size()))
      IMAPSIM_FAIL(s.source, ": metadata.sdc_track_index ", i, " is outside objects[0..",
                   s.tracks.size(), ")");
    if (!s.tracks[i].valid_at(now))
      IMAPSIM_FAIL(s.source, ": metadata.sdc_track_index ", i, " is not valid at the current step ", now);
    s.ego_index = i;
    s.ego_rule = EgoRule::kSdcTrackIndex;
    return;
  }
  Vec2 centroid;
  int count = 0;
  for (const auto& t : s.tracks)
    if (t.type == AgentType::kVehicle && t.valid_at(now)) {
      centroid = centroid + t.position_m[now];
      ++count;
    }
  if (count == 0) IMAPSIM_FAIL(s.source, ": no vehicle is valid at the current step ", now, ", cannot choose an ego");
  centroid = (1.0 / count) * centroid;
  const int last = std::min(s.num_steps - 1, now + 80);
  auto pick = [&](bool whole_window) {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int i = 0; i < static_cast<int>(s.tracks.size()); ++i) {
      const auto& t = s.tracks[i];
      if (t.type != AgentType::kVehicle || !t.valid_at(now)) continue;
      if (whole_window && !t.valid_over(0, last)) continue;
      const double d = (t.position_m[now] - centroid).norm();
      if (d < best_d) best_d = d, best = i;
    }
    return best;
  };
  int best = pick(true);
  if (best < 0) best = pick(false);
  s.ego_index = best;
  s.ego_rule = EgoRule::kNearestToCentroid;
}

void transform_scenario(Scenario& s, const Se2& t) {
  for (auto& track : s.tracks) {
    for (std::size_t k = 0; k < track.valid.size(); ++k) {
      if (!track.valid[k]) continue;
      track.position_m[k] = t.apply(track.position_m[k]);
      track.velocity_mps[k] = t.rotate(track.velocity_mps[k]);
      track.heading_rad[k] += t.yaw_rad;
    }
    if (track.goal_m) track.goal_m = t.apply(*track.goal_m);
  }
  s.road_graph.transform(t);
  for (auto& light : s.traffic_lights) light.stop_point_m = t.apply(light.stop_point_m);
}

Se2 ego_frame(const Scenario& s, int step) {
  const Track& ego = s.ego();
  IMAPSIM_CHECK(ego.valid_at(step), "ego not valid at step ", step);
  return Se2::to_frame_of(ego.position_m[step], ego.heading_rad[step]);
}

}  // namespace imapsim
