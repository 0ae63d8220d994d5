#pragma once
// Featurisation of one policy window, shared by training (WindowDataset) and the
// closed-loop controller (ImapController), so that in simulation the policy sees its inputs
// built by exactly the code it was trained on. The layouts are those of SceneTensors
// (scene_tensors.h, dataset.h):
//   agent state [x_m, y_m, cos, sin, speed_mps] in the window frame; speed = |logged velocity|
//   attributes  [length_m, width_m, type one-hot]
//   map point   [x_m, y_m, ux, uy, light one-hot (stop, caution, go, unknown), road type one-hot]
// A window frame puts its centre agent at the origin facing +x (Se2::to_frame_of); agents are
// the centre first, then the nearest others; map segments are pieces of at most P points of the
// road polylines, nearest to the centre first.
#include <cstdint>
#include <optional>
#include <string_view>
#include <span>
#include <vector>

#include "env/dynamics.h"
#include "env/scenario.h"
#include "env/world_view.h"

namespace imapsim::learning {

// A piece of at most points_per_segment points of one polyline (consecutive pieces share one
// point, so no piece of the line is lost), with the unit direction to the next polyline point
// at each point (the last point of a polyline repeats the previous direction).
struct MapSegment {
  int polyline = 0;            // index in RoadGraph::polylines()
  std::vector<Vec2> points_m;  // scene frame
  std::vector<Vec2> dir;
  Vec2 centre_m;               // a circle holding every point (bounding-box centre)
  double radius_m = 0.0;
};

// Cuts every polyline of `graph` into segments (done once per scene).
std::vector<MapSegment> split_map(const RoadGraph& graph, int points_per_segment);

// The agents i != centre with present[i] != 0 within radius_m of positions[centre], nearest
// first (ties by index). positions and present have one entry per track; positions of absent
// agents are not read.
std::vector<int> nearest_others(std::span<const Vec2> positions, std::span<const std::uint8_t> present,
                                int centre, double radius_m);

// Writes track `tr`'s logged state at step t (which must be valid) in `frame` to out[0..5).
// The heading is rotated as an angle (cos(h + yaw)), as the training windows always did.
void put_logged_state(const Track& tr, int t, const Se2& frame, float* out);
// Writes a simulated state (scene frame) in `frame` to out[0..5); (cos, sin) is rotated as a
// vector, so it stays exactly the unit vector the engine integrates.
void put_state(const AgentState& s, const Se2& frame, float* out);
// Writes track `track`'s state at log step `step` in `frame`, as the policy's consumers read the
// world: the executed state (world.history) for the steps the episode has run, the logged state
// before the episode's start step and after its current step. False when the agent is absent.
bool put_world_state(const WorldView& world, int track, int step, const Se2& frame, float* out);
// Writes [length, width, type one-hot] to out[0..kAgentAttrDim); out must be zero-filled.
void put_attributes(const Track& tr, float* out);

// Indices into `segments` of those with a point within radius_m of centre_m (scene frame),
// nearest first (ties by index), at most max_segments.
std::vector<int> nearest_segments(std::span<const MapSegment> segments, Vec2 centre_m, double radius_m,
                                  int max_segments);

// How a window spends its map budget. kCentre: the segments nearest the centre agent (the
// paper's ego-centred map; the models trained before the local architecture). kAgents: spread
// over every window agent (segments_near_agents), so the others' futures are covered too
// (issue 11: with kCentre half of the moving others end 3 s more than 2 m from every lane).
enum class MapSelection { kCentre, kAgents };
std::string_view to_string(MapSelection m);
std::optional<MapSelection> parse_map_selection(std::string_view name);

// Anchor points of an agent for segments_near_agents: its position and where constant speed and
// heading take it after 1.5 s and 3 s.
std::vector<Vec2> path_anchors(Vec2 position_m, double heading_rad, double speed_mps);

// For every agent (anchors[a]: its anchor points), the segments ranked by distance to its
// anchors (within radius_m), then taken round-robin over the agents, anchors[0] first, skipping
// repeats, up to max_segments. Distances use every 4th point of a segment and its last one.
std::vector<int> segments_near_agents(std::span<const MapSegment> segments,
                                      std::span<const std::vector<Vec2>> anchors, double radius_m,
                                      int max_segments);

// The segments a window uses: nearest_segments around anchors[0][0] for kCentre,
// segments_near_agents for kAgents.
std::vector<int> select_segments(MapSelection selection, std::span<const MapSegment> segments,
                                 std::span<const std::vector<Vec2>> anchors, double radius_m, int max_segments);

// Writes the chosen segments' point features (in `frame`, traffic lights as recorded at
// light_step) to points [L, P, kMapPointDim] and pmask [L, P]: row li is segments[chosen[li]].
// Both buffers must be zero-filled and hold at least chosen.size() rows of P points.
void put_map(const Scenario& sc, std::span<const MapSegment> segments, std::span<const int> chosen,
             const Se2& frame, int light_step, int points_per_segment, float* points, float* pmask);

// Index of the light class of a signal state in the map point features, or -1.
int light_class(SignalState state);

}  // namespace imapsim::learning
