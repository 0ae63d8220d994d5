#pragma once
// The per-object, per-step features that the Waymo Sim Agents metric compares between the log
// and simulated rollouts (WOSAC's metric_features.py, trajectory_features.py,
// interaction_features.py, map_metric_features.py, traffic_light_features.py; re-written here
// from their definitions, in 2-D):
//   kinematic    linear speed and acceleration, angular speed and acceleration: central finite
//                differences over the whole trajectory (history + simulation), headings wrapped
//   interactive  signed box distance to the nearest simulated object (negative = overlap),
//                collision (distance < 0), time to collision with the object followed
//   map          signed distance of the most offroad box corner to the road edge (positive =
//                offroad; road edges keep WOMD's orientation, road on their left), offroad
//                (distance > 0), running a red light (crossing a stop point in a stop state)
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "apps/eval/sim_agents_config.h"
#include "env/scenario.h"

namespace imapsim::apps::eval::sim_agents {

// Boxes of every simulated object over the whole window: steps [0, first_sim_step) are the log's
// history, steps from first_sim_step on are the rollout. Flat arrays indexed [object * steps + t].
struct Trajectories {
  int num_objects = 0, num_steps = 0;
  std::vector<double> x, y, heading;
  std::vector<std::uint8_t> valid;
  std::vector<double> length, width;  // per object
  std::size_t at(int object, int step) const {
    return static_cast<std::size_t>(object) * static_cast<std::size_t>(num_steps) + static_cast<std::size_t>(step);
  }
  void resize(int objects, int steps);
};

// The logged trajectories of `tracks` over steps [0, num_steps) (invalid samples keep validity 0).
Trajectories logged_trajectories(const Scenario& scenario, std::span<const int> tracks, int num_steps);

// Signed distance to the road edges, with WOSAC's sign rule at polyline vertices (a point beyond
// a segment's end takes the sign of the convex or concave corner there). Built once per scene.
class RoadEdges {
 public:
  explicit RoadEdges(const RoadGraph& roads);
  bool empty() const { return polylines_.empty(); }
  // Positive on the right of the nearest edge (offroad), negative on its left; +kFarDistanceM
  // when there are no road edges.
  double signed_distance(Vec2 p) const;

 private:
  struct Chunk {  // up to kChunkSegments consecutive segments of one polyline, with their box
    int polyline, first, last;  // segment range [first, last)
    Vec2 lo, hi;
  };
  double sign_at(int polyline, int segment, Vec2 p) const;
  std::vector<std::vector<Vec2>> polylines_;  // consecutive duplicate points removed
  std::vector<std::uint8_t> cyclic_;
  std::vector<Chunk> chunks_;
};

// Stop points of the scene's traffic lights, each tied to the lanes it controls. WOSAC ties a
// signal to its lane by id; the GPUDrive/Nocturne JSON export drops lane ids (lanes are numbered
// by file position), so where the id names no lane that passes within 1 m of the stop point the
// signal is tied instead to every lane that starts or ends within 1 m of it, and a stop point
// counts as red only while every signal tied to it by position shows stop.
class SignalFences {
 public:
  SignalFences(const Scenario& scenario);
  bool empty() const { return fences_.empty(); }
  int exact() const { return exact_; }            // signals tied by lane id
  int by_position() const { return by_position_; }  // signals tied by stop-point position
  int untied() const { return untied_; }          // signals near no lane: ignored
  // True when an object on the lane nearest to `now` crosses a red stop point of that lane
  // between `before` (step - 1) and `now` (step).
  bool runs_red(Vec2 before, Vec2 now, int step) const;

 private:
  struct Fence {
    Vec2 stop_m, direction;          // the lane's direction at the stop point
    std::vector<int> lanes;          // indices into lanes_
    std::vector<std::vector<SignalState>> signals;  // state per step; red while all show stop
    bool by_position = false;
  };
  int nearest_lane(Vec2 p) const;
  std::vector<std::vector<Vec2>> lanes_;
  std::vector<Fence> fences_;
  int exact_ = 0, by_position_ = 0, untied_ = 0;
};

struct SceneMap {
  explicit SceneMap(const Scenario& scenario) : edges(scenario.road_graph), fences(scenario) {}
  RoadEdges edges;
  SignalFences fences;
};

// Features of the evaluated objects over the simulated steps [first_sim_step, num_steps).
// Histogram features are NaN where undefined (a finite difference off the end of the window or
// across an invalid sample); boolean features are 0/1.
struct RolloutFeatures {
  int num_objects = 0, num_steps = 0;
  std::array<std::vector<double>, kNumFeatures> value;  // [object * num_steps + s]
  std::vector<std::uint8_t> valid;                       // the trajectory's own validity
  std::vector<double> ade_m;                             // per object, WOSAC's definition (below)
  std::size_t at(int object, int s) const {
    return static_cast<std::size_t>(object) * static_cast<std::size_t>(num_steps) + static_cast<std::size_t>(s);
  }
};

// `evaluated`: indices into the trajectories' objects. `log` supplies the reference for ADE: the
// mean displacement over every log-valid step of the whole window, history included (where the
// rollout equals the log), as WOSAC computes it.
RolloutFeatures compute_features(const Trajectories& traj, const Trajectories& log, std::span<const int> evaluated,
                                 int first_sim_step, const SceneMap& map, double dt_s);

}  // namespace imapsim::apps::eval::sim_agents
