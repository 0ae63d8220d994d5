#include "env/io/scenario_summary.h"

#include <sstream>

namespace imapsim {

std::string_view to_string(EgoRule rule) {
  switch (rule) {
    case EgoRule::kSdcTrackIndex: return "sdc_track_index";
    case EgoRule::kNearestToCentroid: return "nearest-to-centroid";
  }
  return "unknown";
}

std::string summarize_scenario(const Scenario& s) {
  int by_type[kNumAgentTypes] = {};
  int valid_vehicles = 0;
  for (const Track& t : s.tracks) {
    ++by_type[static_cast<int>(t.type)];
    if (t.type == AgentType::kVehicle && t.valid_at(s.current_step)) ++valid_vehicles;
  }
  std::ostringstream out;
  out << s.name << ": agents " << s.tracks.size() << " (" << by_type[0] << " veh, " << by_type[1] << " ped, "
      << by_type[2] << " cyc";
  if (by_type[3]) out << ", " << by_type[3] << " other";
  out << "), valid vehicles @" << s.current_step << ": " << valid_vehicles << ", roads " << s.road_graph.size() << " (";
  bool first = true;
  for (int r = 0; r < kNumRoadTypes; ++r) {
    const auto n = s.road_graph.of_type(static_cast<RoadType>(r)).size();
    if (n == 0) continue;
    out << (first ? "" : ", ") << to_string(static_cast<RoadType>(r)) << " " << n;
    first = false;
  }
  out << "), lights " << s.traffic_lights.size() << ", steps " << s.num_steps << ", ego " << s.ego_index << " ("
      << to_string(s.ego_rule) << ")";
  return out.str();
}

}  // namespace imapsim
