#pragma once
// One-line description of a loaded scene, as `imapsim validate` prints it.
#include <string>

#include "env/scenario.h"

namespace imapsim {

// "NAME: agents N (V veh, P ped, C cyc), valid vehicles @10: K, roads R (lane a, road_line b, ...
// zero counts left out), lights L, steps T, ego I (rule)". Counts only valid samples.
std::string summarize_scenario(const Scenario& scenario);

// "sdc_track_index" or "nearest-to-centroid".
std::string_view to_string(EgoRule rule);

}  // namespace imapsim
