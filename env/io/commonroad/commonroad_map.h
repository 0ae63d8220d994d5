#pragma once
// CommonRoad lanelets -> road-graph polylines. Internal to imapsim_commonroad; the rules are
// documented in commonroad_xml.h.
#include <string>
#include <vector>

#include "env/io/commonroad/commonroad_document.h"
#include "env/road_graph.h"

namespace imapsim::commonroad {

// WOMD's map sampling, which the policy's map features were trained on.
inline constexpr double kMaxPointSpacingM = 0.5;
// Two adjacent lanelets' bounds whose vertices all lie this close to the other bound are one
// painted line (the NGSIM files' shared bounds agree within 10 cm; distinct ones differ by
// metres).
inline constexpr double kSharedBoundToleranceM = 0.1;

// Every polyline point within `max_spacing_m` of the next: each segment is cut into equal
// pieces, so the given vertices stay exact; repeated consecutive points are dropped.
std::vector<Vec2> densify(const std::vector<Vec2>& points, double max_spacing_m);

// The lane centre: the point-wise mean of the two bounds (CommonRoad's own centre line) when
// they have as many points, else the mean at equal fractions of each bound's length.
std::vector<Vec2> centre_line(const std::vector<Vec2>& left, const std::vector<Vec2>& right);

// A bound that properly crosses another lanelet's centre line lies inside a junction (turning
// lanes overlap there) and is not emitted. Throws imapsim::Error naming `source`, the lanelet, its id and line on a missing or short
// bound, a duplicate lanelet id, a non-finite or implausible point, and a predecessor,
// successor or adjacent reference to no lanelet of the file.
std::vector<Polyline> lanelets_to_polylines(const std::vector<RawLanelet>& lanelets, const std::string& source);

}  // namespace imapsim::commonroad
