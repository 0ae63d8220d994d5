#pragma once
// Intelligent Driver Model (Treiber, Hennecke, Helbing 2000) car-following along the agent's
// lane, with pure-pursuit steering on the lane centre line. Reactive: it brakes for any present
// agent in its path, whatever controls that agent.
//
// Path. At reset (or at the first act() that sees the agent) the agent takes a lane polyline
// (RoadType::kLane) within lane_search_radius_m whose local direction agrees with its heading
// within lane_heading_tolerance_rad: the nearest, except that each radian between the lane's
// direction 1 s ahead and the agent's heading in 1 s (yaw rate from its last two logged steps)
// counts as 3 m more distance, so that where a turning and a straight lane overlap the one
// matching the agent's motion wins. The WOMD JSON export has no lane
// connectivity, so when the path ahead runs short the controller continues on the lane's
// geometric successor (env/lane_successors.h: its FIRST point closest to the current lane's LAST
// point, within max_lane_join_m, not more than 0.5 m behind it nor 1 m to its side, its start
// direction agreeing with the lane's end direction within the heading tolerance; at a fork the
// straightest). With no such lane the path goes on straight past the lane end. Vehicles and cyclists with no lane nearby, and
// pedestrians always, fall back to constant velocity (zero yaw rate, desired speed = speed at
// reset) with IDM braking for agents straight ahead along their heading.
//
// Speed. accel = a [1 - (v/v0)^delta - (s*/s)^2], s* = s0 + max(0, v T + v dv / (2 sqrt(a b))),
// with s the gap to the leader and dv = v - v_leader (v_leader = leader speed projected on the
// path direction). v0 is desired_speed_mps when given, else max(speed at reset, largest logged
// speed of the track over its valid steps), so a car parked in the log stays parked. Below
// kParkedSpeedMps the agent simply brakes (at most b) to a stop. Corners: IDM has no notion of
// curves, so each corner ahead (curvature kappa over 4 m chords) sets a corner speed
// v_c = min(sqrt(max_lateral_accel_mps2 / kappa), 0.9 max_yaw_rate / kappa); v0 is capped by
// sqrt(v_c^2 + 2 b d) (d the distance to the corner), and once reaching v_c there needs a
// deceleration (v^2 - v_c^2) / 2d of at least b/2, the agent brakes with that deceleration. The leader is the present
// agent ahead along the path, within lookahead_m, whose centre lies within lane_half_width_m of
// the path centre line or whose box reaches into the agent's own corridor (half its width);
// gap = arc-length distance of the centres minus the two boxes' half extents along the path.
//
// Steering. yaw rate = 2 v sin(alpha) / L, alpha the angle from the heading to the path point
// L_d = clamp(pursuit_time_s * v, pursuit_min_m, pursuit_max_m) ahead of the agent's projection
// (L its distance). Output is clipped to the DynamicsConfig bounds. Deterministic: no RNG, fixed
// iteration order.
#include <limits>
#include <optional>
#include <vector>

#include "agents/controller.h"
#include "env/lane_successors.h"

namespace imapsim {

struct ControllerParams;

struct IdmConfig {
  std::optional<double> desired_speed_mps;  // same v0 for every agent; default per agent (above)
  double time_headway_s = 1.5;              // T
  double min_gap_m = 2.0;                   // s0
  double max_accel_mps2 = 1.5;              // a
  double comfortable_decel_mps2 = 2.0;      // b
  double exponent = 4.0;                    // delta
  double lookahead_m = 60.0;                // leader search distance along the path
  double lane_search_radius_m = 2.0;        // lane must be this close at reset
  double lane_heading_tolerance_rad = 0.7853981633974483;  // 45 degrees
  double lane_half_width_m = 1.8;
  double max_lane_join_m = 3.0;             // lane end to next lane start
  double pursuit_time_s = 1.0;
  double pursuit_min_m = 5.0;
  double pursuit_max_m = 25.0;
  double max_lateral_accel_mps2 = 3.0;      // corner speed limit v^2 kappa <= this

  // Reads the parameters of the same names (desired_speed_mps, time_headway_s, ...; the
  // tolerance as lane_heading_tolerance_deg). Throws Error on a non-positive value where a
  // positive one is needed.
  static IdmConfig from_params(const ControllerParams& params);
};

class IdmController final : public Controller {
 public:
  static constexpr double kParkedSpeedMps = 0.2;

  explicit IdmController(IdmConfig config = {});
  explicit IdmController(const ControllerParams& params);
  ~IdmController() override;
  // Copies carry every agent's path and lane cache: a planner can clone a controller mid
  // episode and roll the copy out without disturbing the original.
  IdmController(const IdmController&);
  IdmController(IdmController&&) noexcept;
  IdmController& operator=(const IdmController&);
  IdmController& operator=(IdmController&&) noexcept;

  std::string name() const override { return "idm"; }
  void reset(const WorldView& world, std::span<const int> agents, std::uint64_t seed) override;
  void act(const WorldView& world, std::span<const int> agents, std::span<Action> out) override;

  const IdmConfig& config() const { return config_; }
  // Polyline index (RoadGraph::polylines()) of the lane under the agent's last projection;
  // nullopt for a fallback agent, an agent not yet seen, or one past the end of its last lane.
  std::optional<int> lane_of(int agent) const;
  // The v0 the agent drives with (NaN for an agent not yet seen).
  double desired_speed_of(int agent) const;
  // Track index of the leader found at the last act(), or -1.
  int leader_of(int agent) const;

 private:
  struct LaneInfo;
  struct Path;
  struct AgentData;

  void prepare_lanes(const Scenario& scenario);
  void init_agent(const WorldView& world, int agent);
  void extend(Path& path, double needed_s);
  struct CornerLimit {
    double speed_mps = std::numeric_limits<double>::infinity();   // cap on v0
    double accel_mps2 = std::numeric_limits<double>::infinity();  // cap on the acceleration
  };
  CornerLimit corner_limit(const Path& path, int seg, double s_self, double v,
                           const DynamicsConfig& dyn) const;
  Action act_one(const WorldView& world, int agent, double max_half_diag_m);

  struct Chunk {
    int first, last;  // path segments
    Vec2 lo, hi;      // inflated bounding box
  };

  IdmConfig config_;
  const Scenario* scenario_ = nullptr;  // seen at reset: lanes are read from it; act() checks it
  LaneSuccessors successors_;           // lane ends and successors of scenario_'s road graph
  std::vector<LaneInfo> lanes_;         // per polyline index (non-lanes left empty)
  std::vector<AgentData> agents_;       // per track index
  std::vector<Chunk> chunks_;           // scratch of act_one, kept to avoid reallocations
};

}  // namespace imapsim
