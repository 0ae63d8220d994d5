#pragma once
// CommonRoad scenarios (https://commonroad.in.tum.de, XML format 2020a) -> Scenario: lanelet
// maps and recorded traffic, e.g. the NGSIM US-101 / Lankershim / Peachtree scenes. The
// scenario loader's registry (env/io/scenario_loader.h) recognises them by content, plain or
// gzip: FILE.xml, FILE.xml.gz, or any name.
//
// Interpretation:
// - Root <commonRoad> with commonRoadVersion="2020a" (another version is an error: older ones
//   lay obstacles out differently). timeStepSize must be 0.1 s, the simulator's step; another
//   step size is an error (no resampling). name = scenario_id = benchmarkID (else the file
//   name). Elements not listed here (traffic signs and lights, intersections, planning
//   problems, tags, location) are skipped.
// - Time: num_steps = 1 + the last time step of any dynamic obstacle (any length: the NGSIM
//   scenes run 11 to 167 steps), current_step = min(10, num_steps - 1) as in WOMD.
// - Map, per <lanelet> in file order (Polyline::id = the lanelet's id for all three):
//   * a kLane polyline: the centre line, the point-wise mean of leftBound and rightBound
//     (CommonRoad's own definition; bounds of unequal point counts are averaged at equal
//     fractions of their lengths), densified so that points are at most 0.5 m apart (WOMD's
//     sampling, which the policy's map features expect); successor_ids / predecessor_ids are
//     the lanelet's <successor> / <predecessor> refs.
//   * its leftBound and rightBound, densified the same way (given vertices kept exactly): a
//     kRoadLine where a lanelet lies beside it (adjacentLeft/adjacentRight, named by either of
//     the two lanelets), else a kRoadEdge. A bound that two adjacent lanelets share (every
//     vertex of each within 10 cm of the other) is emitted once.
//   Except inside junctions: a bound (line or edge) that crosses another lanelet's centre
//   line is not emitted. Turning lanes overlap there, so such bounds are neither curbs nor
//   painted lines; as road edges they would put every vehicle crossing the junction offroad.
//   WOMD maps, too, have only lane centres inside junctions. Curbs at the corners cross no
//   lane and stay. (laneletType is not read: a crosswalk lanelet would count as a lane.)
// - Traffic: each <dynamicObstacle> is a track (id = its id) valid from its initialState's
//   time step through its trajectory, which must hold one <state> per step after it, in order;
//   before and after, it is invalid. Per step: position = <position><point>, heading =
//   <orientation> (radians, as recorded), velocity = <velocity> (speed along the heading,
//   m/s) times (cos, sin) of the heading; acceleration and other fields are not used. Only
//   <exact> values are accepted (an interval is not a recorded state). Size: <rectangle>
//   length and width, or <circle> 2r x 2r. Goal = the last valid position.
// - <staticObstacle>s are parked objects: valid at every step at their initialState pose with
//   zero velocity, appended after the dynamic tracks.
// - Types (commonroad_agent_type): car, truck, bus, taxi, priorityVehicle, parkedVehicle ->
//   vehicle; bicycle, motorcycle -> cyclist (as the Lyft reader maps MOTORCYCLE); pedestrian
//   -> pedestrian; unknown, train, constructionZone, roadBoundary, building, pillar, median ->
//   other. Any other type is an error.
// - Ego: recorded CommonRoad files do not mark one (their planning problem's vehicle is not
//   among the obstacles), so choose_ego()'s rule (env/scenario.h) applies over the dynamic
//   obstacles only: the vehicle valid over the whole window nearest to the centroid of the
//   vehicles valid at current_step. A parked object is never the ego.
// Every problem throws imapsim::Error naming the file, the line, the element and its id.
#include <optional>
#include <string>
#include <string_view>

#include "env/scenario.h"

namespace imapsim {

inline constexpr double kCommonRoadDtS = 0.1;
inline constexpr int kCommonRoadCurrentStep = 10;
// The largest time step accepted (1000 s at 0.1 s): a corrupt step number must not allocate
// tracks of billions of steps.
inline constexpr std::int64_t kCommonRoadMaxStep = 10000;

// The agent type of a CommonRoad obstacle type (table above), nullopt when unknown.
std::optional<AgentType> commonroad_agent_type(std::string_view type);

// True when `text` (a file's first bytes, already gunzipped) opens a <commonRoad> document:
// after an optional BOM, whitespace, XML declaration, comments and DOCTYPE. Never throws.
bool looks_like_commonroad_xml(std::string_view text);

// Parses one CommonRoad XML document held in memory (plain text; gunzip first). `source`
// names it in messages and becomes Scenario::source.
Scenario parse_commonroad_xml(std::string_view text, const std::string& source);

}  // namespace imapsim
