#include "env/agent_assignment.h"

#include <algorithm>
#include <set>

#include "env/core/error.h"

namespace imapsim {

AgentAssignmentResult assign_agents(const AgentAssignment& rules, const Scenario& s, int start,
                                    const std::string& config_name) {
  IMAPSIM_CHECK(s.ego_index >= 0, "assign_agents: the scenario has no ego");
  std::set<std::int64_t> ids;
  for (const Track& t : s.tracks) ids.insert(t.id);
  for (const auto& [id, spec] : rules.overrides)
    if (!ids.count(id))
      IMAPSIM_FAIL(config_name, ": agents.overrides names agent id ", id, ", which scene ", s.name, " does not have");
  const int n = static_cast<int>(s.tracks.size());
  AgentAssignmentResult out;
  out.controllers.assign(n, rules.rest);
  const Vec2 ego_p = s.ego().position_m[start];
  for (int i = 0; i < n; ++i) {
    const Track& t = s.tracks[i];
    if (i == s.ego_index) {
      out.controllers[i] = rules.ego;
    } else if (auto o = rules.overrides.find(t.id); o != rules.overrides.end()) {
      out.controllers[i] = o->second;
      if (o->second.name != kLogReplay) out.others.push_back(i);
    } else if (t.valid_at(start) &&
               std::find(rules.others_types.begin(), rules.others_types.end(), t.type) != rules.others_types.end() &&
               (t.position_m[start] - ego_p).norm() <= rules.others_radius_m) {
      out.controllers[i] = rules.others;
      out.others.push_back(i);
    }
  }
  return out;
}

std::vector<std::int64_t> simulated_ids(const Scenario& s, const std::vector<ControllerSpec>& controllers, int step) {
  std::vector<std::int64_t> ids;
  for (std::size_t i = 0; i < controllers.size(); ++i)
    if (controllers[i].name != kLogReplay && s.tracks[i].valid_at(step)) ids.push_back(s.tracks[i].id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace imapsim
