#include "agents/idm.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "agents/pure_pursuit.h"
#include "agents/registry.h"
#include "env/core/error.h"
#include "env/core/polyline.h"

namespace imapsim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr double kMinGapM = 0.1;         // keeps (s*/s)^2 finite when boxes touch
constexpr int kChunkSegments = 8;        // leader search: path segments per bounding box
constexpr double kCurvatureSpanM = 4.0;  // chord length of the curvature estimate
constexpr double kCornerBrakeStart = 0.5;  // brake for a corner once it needs >= 0.5 b
constexpr double kYawRateMargin = 0.9;   // corner speed keeps the yaw rate below 90% of its bound
constexpr double kLaneChoicePredictS = 1.0;            // lane choice looks this far ahead
constexpr double kLaneChoiceMinAheadM = 2.0;           // and at least this far
constexpr double kLaneChoiceHeadingWeightMPerRad = 3.0;  // metres of distance per radian off

// |v| without std::hypot's overflow care (slow, and our coordinates are metres near the ego).
double length(Vec2 v) { return std::sqrt(v.dot(v)); }

Vec2 unit_or(Vec2 v, Vec2 fallback) {
  const double n = length(v);
  return n > 1e-12 ? (1.0 / n) * v : fallback;
}

}  // namespace

struct IdmController::LaneInfo {
  Vec2 lo, hi;  // bounding box (usable lanes only)
};

// The centre line an agent follows: lane points concatenated, then possibly a straight
// extension. Arc lengths s grow monotonically; segment k joins pts[k] and pts[k+1].
struct IdmController::Path {
  std::vector<Vec2> pts;
  std::vector<double> s;
  std::vector<int> seg_lane;  // lane of each segment (-1: straight extension)
  int last_lane = -1;         // lane the path currently ends on
  bool open_end = false;      // the last segment is a straight extension
  int hint = 0;               // segment of the agent's last projection

  int segments() const { return static_cast<int>(pts.size()) - 1; }
  void push(Vec2 p, int lane) {
    if (!pts.empty() && length(p - pts.back()) < 1e-9) return;
    if (!pts.empty()) {
      s.push_back(s.back() + length(p - pts.back()));
      seg_lane.push_back(lane);
    } else {
      s.push_back(0.0);
    }
    pts.push_back(p);
  }
  // Segment containing arc length `at`, searched from `from` (paths are walked locally).
  int segment_at(double at, int from) const {
    int k = std::clamp(from, 0, segments() - 1);
    while (k > 0 && s[static_cast<std::size_t>(k)] > at) --k;
    while (k + 1 < segments() && s[static_cast<std::size_t>(k + 1)] <= at) ++k;
    return k;
  }
  Vec2 point_at(double at, int from) const {
    const int k = segment_at(at, from);
    const auto uk = static_cast<std::size_t>(k);
    const double len = s[uk + 1] - s[uk];
    const double u = len > 0 ? (at - s[uk]) / len : 0.0;  // may exceed 1 on the last segment
    return pts[uk] + u * (pts[uk + 1] - pts[uk]);
  }
};

namespace {
struct Projection {
  int seg = 0;
  double s = 0.0;
  double distance_m = kInf;
};

// Closest point to p on segments [first, last] of a path given by pts and s.
Projection project_segments(const std::vector<Vec2>& pts, const std::vector<double>& s, Vec2 p,
                            int first, int last) {
  const PolylinePoint c = closest_on_polyline(pts, p, first, last);
  if (c.segment < 0 || pts.size() < 2) return {};
  const auto k = static_cast<std::size_t>(c.segment);
  return {c.segment, s[k] + c.u * (s[k + 1] - s[k]), c.distance_m};
}
}  // namespace

struct IdmController::AgentData {
  bool seen = false;
  bool follows_lane = false;
  double desired_speed_mps = std::numeric_limits<double>::quiet_NaN();
  int leader = -1;
  Path path;
};

IdmConfig IdmConfig::from_params(const ControllerParams& p) {
  IdmConfig c;
  if (p.has("desired_speed_mps")) c.desired_speed_mps = p.get("desired_speed_mps", 0.0);
  c.time_headway_s = p.get("time_headway_s", c.time_headway_s);
  c.min_gap_m = p.get("min_gap_m", c.min_gap_m);
  c.max_accel_mps2 = p.get("max_accel_mps2", c.max_accel_mps2);
  c.comfortable_decel_mps2 = p.get("comfortable_decel_mps2", c.comfortable_decel_mps2);
  c.exponent = p.get("exponent", c.exponent);
  c.lookahead_m = p.get("lookahead_m", c.lookahead_m);
  c.lane_search_radius_m = p.get("lane_search_radius_m", c.lane_search_radius_m);
  c.lane_heading_tolerance_rad =
      p.get("lane_heading_tolerance_deg", c.lane_heading_tolerance_rad * 180.0 / kPi) * kPi /
      180.0;
  c.lane_half_width_m = p.get("lane_half_width_m", c.lane_half_width_m);
  c.max_lane_join_m = p.get("max_lane_join_m", c.max_lane_join_m);
  c.pursuit_time_s = p.get("pursuit_time_s", c.pursuit_time_s);
  c.pursuit_min_m = p.get("pursuit_min_m", c.pursuit_min_m);
  c.pursuit_max_m = p.get("pursuit_max_m", c.pursuit_max_m);
  c.max_lateral_accel_mps2 = p.get("max_lateral_accel_mps2", c.max_lateral_accel_mps2);

  auto positive = [](const char* name, double v) {
    if (!(v > 0)) IMAPSIM_FAIL("idm parameter '", name, "' must be positive, got ", v);
  };
  auto non_negative = [](const char* name, double v) {
    if (!(v >= 0)) IMAPSIM_FAIL("idm parameter '", name, "' must be >= 0, got ", v);
  };
  if (c.desired_speed_mps) non_negative("desired_speed_mps", *c.desired_speed_mps);
  non_negative("time_headway_s", c.time_headway_s);
  non_negative("min_gap_m", c.min_gap_m);
  positive("max_accel_mps2", c.max_accel_mps2);
  positive("comfortable_decel_mps2", c.comfortable_decel_mps2);
  positive("exponent", c.exponent);
  positive("lookahead_m", c.lookahead_m);
  non_negative("lane_search_radius_m", c.lane_search_radius_m);
  positive("lane_heading_tolerance_deg", c.lane_heading_tolerance_rad);
  positive("lane_half_width_m", c.lane_half_width_m);
  non_negative("max_lane_join_m", c.max_lane_join_m);
  non_negative("pursuit_time_s", c.pursuit_time_s);
  positive("pursuit_min_m", c.pursuit_min_m);
  positive("max_lateral_accel_mps2", c.max_lateral_accel_mps2);
  if (c.pursuit_max_m < c.pursuit_min_m)
    IMAPSIM_FAIL("idm parameter 'pursuit_max_m' (", c.pursuit_max_m,
                 ") must be >= 'pursuit_min_m' (", c.pursuit_min_m, ")");
  return c;
}

IdmController::IdmController(IdmConfig config) : config_(config) {}
IdmController::IdmController(const ControllerParams& params)
    : config_(IdmConfig::from_params(params)) {}
IdmController::~IdmController() = default;
IdmController::IdmController(const IdmController&) = default;
IdmController::IdmController(IdmController&&) noexcept = default;
IdmController& IdmController::operator=(const IdmController&) = default;
IdmController& IdmController::operator=(IdmController&&) noexcept = default;

void IdmController::prepare_lanes(const Scenario& scenario) {
  const RoadGraph& graph = scenario.road_graph;
  LaneJoinRule rule;
  rule.max_join_m = config_.max_lane_join_m;
  rule.heading_tolerance_rad = config_.lane_heading_tolerance_rad;
  successors_ = LaneSuccessors(graph, rule);
  lanes_.assign(graph.size(), LaneInfo{});
  for (int i : graph.of_type(RoadType::kLane)) {
    if (!successors_.ends(i).usable) continue;
    const auto& pts = graph.polylines()[static_cast<std::size_t>(i)].points_m;
    LaneInfo& lane = lanes_[static_cast<std::size_t>(i)];
    lane.lo = lane.hi = pts.front();
    for (Vec2 p : pts) {
      lane.lo = {std::min(lane.lo.x, p.x), std::min(lane.lo.y, p.y)};
      lane.hi = {std::max(lane.hi.x, p.x), std::max(lane.hi.y, p.y)};
    }
  }
}

void IdmController::reset(const WorldView& world, std::span<const int> agents, std::uint64_t) {
  scenario_ = &world.scenario;
  prepare_lanes(world.scenario);
  agents_.assign(world.scenario.tracks.size(), AgentData{});
  const EnvState& now = world.now();
  for (int i : agents) {
    IMAPSIM_CHECK(i >= 0 && i < static_cast<int>(agents_.size()), "agent index ", i);
    if (static_cast<std::size_t>(i) < now.present.size() && now.present[static_cast<std::size_t>(i)])
      init_agent(world, i);
  }
}

void IdmController::init_agent(const WorldView& world, int agent) {
  const Scenario& sc = world.scenario;
  const auto ua = static_cast<std::size_t>(agent);
  const Track& track = sc.tracks[ua];
  const AgentState& st = world.now().agents.at(ua);
  AgentData& data = agents_[ua];
  data = AgentData{};
  data.seen = true;
  const Vec2 p = st.position();
  const Vec2 heading = unit_or({st.cos_heading, st.sin_heading}, {1, 0});

  // Yaw rate from the last two logged steps, to tell a lane that turns from one that goes on
  // straight where they overlap (at an intersection entry both agree with the heading now).
  const int t_now = world.now().step;
  double yaw_rate = 0.0;
  if (track.valid_at(t_now) && track.valid_at(t_now - 1) && sc.dt_s > 0)
    yaw_rate = wrap_angle(track.heading_rad[static_cast<std::size_t>(t_now)] -
                          track.heading_rad[static_cast<std::size_t>(t_now - 1)]) / sc.dt_s;
  const double predicted_heading = std::atan2(heading.y, heading.x) + yaw_rate * kLaneChoicePredictS;
  const Vec2 predicted_dir{std::cos(predicted_heading), std::sin(predicted_heading)};
  const double ahead_m = std::max(kLaneChoiceMinAheadM, std::max(0.0, st.speed_mps) * kLaneChoicePredictS);

  // Best agreeing lane: distance plus a penalty for disagreeing with where the agent will head
  // in kLaneChoicePredictS. The bounding boxes spare most projections.
  int best_lane = -1;
  PolylineHit best_hit;
  double best_score = kInf;
  if (track.type != AgentType::kPedestrian) {
    const double r = config_.lane_search_radius_m;
    for (int i : sc.road_graph.of_type(RoadType::kLane)) {
      const LaneInfo& lane = lanes_[static_cast<std::size_t>(i)];
      if (!successors_.ends(i).usable || p.x < lane.lo.x - r || p.x > lane.hi.x + r || p.y < lane.lo.y - r ||
          p.y > lane.hi.y + r)
        continue;
      const PolylineHit hit = sc.road_graph.project(i, p);
      if (hit.distance_m > r) continue;
      const auto& pts = sc.road_graph.polylines()[static_cast<std::size_t>(i)].points_m;
      if (angle_between(smoothed_direction(pts, hit.segment), heading) >
          config_.lane_heading_tolerance_rad)
        continue;
      // The lane's direction ahead_m further on (its end direction past its end).
      int seg = hit.segment;
      double along = (pts[static_cast<std::size_t>(seg) + 1] - hit.closest_m).norm();
      while (along < ahead_m && seg + 2 < static_cast<int>(pts.size())) {
        ++seg;
        along += (pts[static_cast<std::size_t>(seg) + 1] - pts[static_cast<std::size_t>(seg)]).norm();
      }
      const Vec2 dir_ahead = along < ahead_m ? successors_.ends(i).end_dir : smoothed_direction(pts, seg);
      const double score = hit.distance_m + kLaneChoiceHeadingWeightMPerRad * angle_between(dir_ahead, predicted_dir);
      if (score >= best_score) continue;
      best_score = score;
      best_lane = i;
      best_hit = hit;
    }
  }

  Path& path = data.path;
  if (best_lane >= 0) {
    data.follows_lane = true;
    for (Vec2 q : sc.road_graph.polylines()[static_cast<std::size_t>(best_lane)].points_m)
      path.push(q, best_lane);
    path.last_lane = best_lane;
    path.hint = std::clamp(best_hit.segment, 0, path.segments() - 1);
    if (config_.desired_speed_mps) {
      data.desired_speed_mps = *config_.desired_speed_mps;
    } else {
      double v0 = st.speed_mps;
      for (std::size_t t = 0; t < track.valid.size() && t < track.velocity_mps.size(); ++t)
        if (track.valid[t]) v0 = std::max(v0, track.velocity_mps[t].norm());
      data.desired_speed_mps = v0;
    }
  } else {
    // Constant velocity along the current heading, braking for whatever is straight ahead.
    data.follows_lane = false;
    path.push(p, -1);
    path.push(p + 1.0 * heading, -1);
    path.open_end = true;
    path.hint = 0;
    data.desired_speed_mps = st.speed_mps;
  }
}

void IdmController::extend(Path& path, double needed_s) {
  // Each pass appends a lane or lengthens the straight end; the guard stops lane cycles made of
  // tiny lanes from spinning (a real path needs a handful of lanes per episode).
  for (int guard = 0; path.s.back() < needed_s && guard < 64; ++guard) {
    if (!path.open_end) {
      const int next = path.last_lane >= 0 ? successors_.successor(path.last_lane) : -1;
      if (next >= 0) {
        const auto& pts = scenario_->road_graph.polylines()[static_cast<std::size_t>(next)].points_m;
        for (std::size_t k = 0; k < pts.size(); ++k)
          path.push(pts[k], k == 0 ? path.last_lane : next);  // the join belongs to the old lane
        path.last_lane = next;
        continue;
      }
      const Vec2 dir = path.last_lane >= 0
                           ? successors_.ends(path.last_lane).end_dir
                           : Vec2{1, 0};
      path.push(path.pts.back() + (needed_s - path.s.back() + 10.0) * dir, -1);
      path.open_end = true;
      continue;
    }
    const std::size_t n = path.pts.size();
    const Vec2 dir = unit_or(path.pts[n - 1] - path.pts[n - 2], {1, 0});
    const double extra = needed_s - path.s.back() + 10.0;
    path.pts[n - 1] = path.pts[n - 1] + extra * dir;
    path.s[n - 1] += extra;
  }
}

IdmController::CornerLimit IdmController::corner_limit(const Path& path, int seg, double s_self,
                                                      double v, const DynamicsConfig& dyn) const {
  // Corners within comfortable braking distance (plus the pursuit lookahead), measured from
  // the heading change between chords of >= kCurvatureSpanM: finer chords would read the
  // centimetre jitter of WOMD points as curvature.
  const double b = config_.comfortable_decel_mps2;
  const double horizon = s_self + v * v / (2.0 * b) + config_.pursuit_max_m + kCurvatureSpanM;
  CornerLimit limit;
  // Chords start one span behind the agent, so that the first corner measured is where it is.
  const int first = path.segment_at(s_self - kCurvatureSpanM, seg);
  Vec2 a_pt = path.pts[static_cast<std::size_t>(first)], prev_dir;
  double a_s = path.s[static_cast<std::size_t>(first)], prev_len = 0.0;
  bool have_prev = false;
  for (int k = first + 1; k < static_cast<int>(path.pts.size()); ++k) {
    const auto uk = static_cast<std::size_t>(k);
    if (path.s[uk] > horizon) break;
    const double len = path.s[uk] - a_s;
    if (len < kCurvatureSpanM) continue;
    const Vec2 dir = unit_or(path.pts[uk] - a_pt, {1, 0});
    if (have_prev) {
      const double kappa = angle_between(prev_dir, dir) / (0.5 * (prev_len + len));
      if (kappa > 1e-9) {
        const double v_corner = std::min(std::sqrt(config_.max_lateral_accel_mps2 / kappa),
                                         kYawRateMargin * dyn.max_yaw_rate_radps / kappa);
        // From the start of the first chord: the estimate peaks a chord into a bend.
        const double d = std::max(0.0, a_s - prev_len - s_self);
        // Cap: the speed from which braking at b reaches v_corner at the corner.
        limit.speed_mps = std::min(limit.speed_mps, std::sqrt(v_corner * v_corner + 2.0 * b * d));
        // Braking: the constant deceleration that reaches v_corner there, once it is worth it.
        if (v > v_corner) {
          const double need = (v * v - v_corner * v_corner) / (2.0 * std::max(d, kMinGapM));
          if (need >= kCornerBrakeStart * b) limit.accel_mps2 = std::min(limit.accel_mps2, -need);
        }
      }
    }
    prev_dir = dir;
    prev_len = len;
    have_prev = true;
    a_pt = path.pts[uk];
    a_s = path.s[uk];
  }
  return limit;
}

Action IdmController::act_one(const WorldView& world, int agent, double max_half_diag_m) {
  const auto ua = static_cast<std::size_t>(agent);
  AgentData& data = agents_[ua];
  Path& path = data.path;
  const EnvState& now = world.now();
  const AgentState& st = now.agents[ua];
  const Track& track = world.scenario.tracks[ua];
  const Vec2 p = st.position();
  const double v = std::max(0.0, st.speed_mps);
  const double dt = world.dynamics.dt_s;

  // Parked (in the log, hence in the simulation) and standing: nothing to decide.
  if (data.desired_speed_mps < kParkedSpeedMps && v <= 0.0) {
    data.leader = -1;
    return Action{};
  }

  // Where the agent is on its path: a local search around last step's segment.
  const double hint_s = path.s[static_cast<std::size_t>(path.hint)];
  const double reach = std::max(5.0, 3.0 * v * dt + 2.0);
  extend(path, hint_s + reach + std::max(config_.lookahead_m, config_.pursuit_max_m) + 5.0);
  Projection self = project_segments(path.pts, path.s, p, path.segment_at(hint_s - 3.0, path.hint),
                                     path.segment_at(hint_s + reach, path.hint));
  path.hint = self.seg;
  const double s_self = self.s;
  const double half_length = 0.5 * track.length_m, half_width = 0.5 * track.width_m;

  // Leader: the closest present agent ahead inside the corridor. The path window is cut into
  // chunks with inflated bounding boxes; a centre outside every box is too far from the path
  // to matter, and one inside is projected only onto the chunks that contain it. This gives the
  // same answer as projecting onto the whole window, at a fraction of the cost.
  const int first = self.seg;
  const int last = path.segment_at(s_self + config_.lookahead_m, first);
  const double inflate = std::max(config_.lane_half_width_m, half_width) + max_half_diag_m;
  chunks_.clear();
  Vec2 lo{kInf, kInf}, hi{-kInf, -kInf};
  for (int k = first; k <= last; k += kChunkSegments) {
    Chunk c{k, std::min(last, k + kChunkSegments - 1), path.pts[static_cast<std::size_t>(k)],
            path.pts[static_cast<std::size_t>(k)]};
    for (int m = k + 1; m <= c.last + 1; ++m) {
      const Vec2 q = path.pts[static_cast<std::size_t>(m)];
      c.lo = {std::min(c.lo.x, q.x), std::min(c.lo.y, q.y)};
      c.hi = {std::max(c.hi.x, q.x), std::max(c.hi.y, q.y)};
    }
    c.lo = {c.lo.x - inflate, c.lo.y - inflate};
    c.hi = {c.hi.x + inflate, c.hi.y + inflate};
    lo = {std::min(lo.x, c.lo.x), std::min(lo.y, c.lo.y)};
    hi = {std::max(hi.x, c.hi.x), std::max(hi.y, c.hi.y)};
    chunks_.push_back(c);
  }

  double best_gap = kInf, leader_speed = 0.0;
  int leader = -1;
  for (std::size_t j = 0; j < now.agents.size(); ++j) {
    if (j == ua || j >= now.present.size() || !now.present[j]) continue;
    const AgentState& other = now.agents[j];
    const Vec2 q = other.position();
    if (q.x < lo.x || q.x > hi.x || q.y < lo.y || q.y > hi.y) continue;
    Projection hit;
    for (const Chunk& c : chunks_) {
      if (q.x < c.lo.x || q.x > c.hi.x || q.y < c.lo.y || q.y > c.hi.y) continue;
      const Projection h = project_segments(path.pts, path.s, q, c.first, c.last);
      if (h.distance_m < hit.distance_m) hit = h;
    }
    if (!(hit.distance_m < kInf)) continue;
    if (!(hit.s > s_self) || hit.s - s_self > config_.lookahead_m) continue;
    const auto uk = static_cast<std::size_t>(hit.seg);
    const Vec2 dir = unit_or(path.pts[uk + 1] - path.pts[uk], {1, 0});
    const double c = std::fabs(dir.dot({other.cos_heading, other.sin_heading}));
    const double s = std::fabs(dir.cross({other.cos_heading, other.sin_heading}));
    const Track& ot = world.scenario.tracks[j];
    const double ext_lat = 0.5 * ot.length_m * s + 0.5 * ot.width_m * c;
    const double ext_lon = 0.5 * ot.length_m * c + 0.5 * ot.width_m * s;
    if (hit.distance_m > config_.lane_half_width_m && hit.distance_m - ext_lat > half_width) continue;
    const double gap = hit.s - s_self - half_length - ext_lon;
    if (gap < best_gap) {
      best_gap = gap;
      leader = static_cast<int>(j);
      leader_speed = other.speed_mps * dir.dot({other.cos_heading, other.sin_heading});
    }
  }
  data.leader = leader;

  // IDM longitudinal acceleration.
  const double a = config_.max_accel_mps2, b = config_.comfortable_decel_mps2;
  double v0 = data.desired_speed_mps;
  CornerLimit corner;
  if (data.follows_lane && v0 >= kParkedSpeedMps) {
    corner = corner_limit(path, self.seg, s_self, v, world.dynamics);
    v0 = std::max(kParkedSpeedMps, std::min(v0, corner.speed_mps));
  }
  double accel = v0 < kParkedSpeedMps ? -std::min(b, dt > 0 ? v / dt : b)
                                       : a * (1.0 - std::pow(v / v0, config_.exponent));
  if (leader >= 0) {
    const double dv = v - leader_speed;
    const double s_star = config_.min_gap_m +
                          std::max(0.0, v * config_.time_headway_s + v * dv / (2.0 * std::sqrt(a * b)));
    const double ratio = s_star / std::max(best_gap, kMinGapM);
    accel -= a * ratio * ratio;
  }
  accel = std::min(accel, corner.accel_mps2);

  // Pure pursuit on the path; fallback agents keep their heading.
  double yaw_rate = 0.0;
  if (data.follows_lane && v > 0) {
    const double ld = pursuit_lookahead_m(v, config_.pursuit_time_s, config_.pursuit_min_m, config_.pursuit_max_m);
    yaw_rate = pure_pursuit_yaw_rate({st.cos_heading, st.sin_heading}, path.point_at(s_self + ld, self.seg) - p, v);
  }

  const DynamicsConfig& dyn = world.dynamics;
  return Action{std::clamp(accel, -dyn.max_accel_mps2, dyn.max_accel_mps2),
                std::clamp(yaw_rate, -dyn.max_yaw_rate_radps, dyn.max_yaw_rate_radps)};
}

void IdmController::act(const WorldView& world, std::span<const int> agents, std::span<Action> out) {
  IMAPSIM_CHECK(out.size() == agents.size(), "act: ", out.size(), " actions for ", agents.size(),
                " agents");
  IMAPSIM_CHECK(scenario_ == &world.scenario, "IdmController::act before reset, or with another "
                                              "scenario than the one given at reset");
  const EnvState& now = world.now();
  IMAPSIM_CHECK(now.agents.size() == world.scenario.tracks.size(), "state has ", now.agents.size(),
                " agents for ", world.scenario.tracks.size(), " tracks");
  // The largest box among present agents bounds how far outside the corridor a centre can lie
  // and still reach into it.
  double max_half_diag = 0.0;
  for (std::size_t j = 0; j < now.agents.size(); ++j)
    if (j < now.present.size() && now.present[j]) {
      const Track& t = world.scenario.tracks[j];
      max_half_diag = std::max(max_half_diag, 0.5 * std::hypot(t.length_m, t.width_m));
    }
  for (std::size_t k = 0; k < agents.size(); ++k) {
    const int i = agents[k];
    IMAPSIM_CHECK(i >= 0 && i < static_cast<int>(agents_.size()), "agent index ", i);
    if (!agents_[static_cast<std::size_t>(i)].seen) init_agent(world, i);
    out[k] = act_one(world, i, max_half_diag);
  }
}

std::optional<int> IdmController::lane_of(int agent) const {
  if (agent < 0 || agent >= static_cast<int>(agents_.size())) return std::nullopt;
  const AgentData& data = agents_[static_cast<std::size_t>(agent)];
  if (!data.seen || !data.follows_lane) return std::nullopt;
  const int lane = data.path.seg_lane[static_cast<std::size_t>(data.path.hint)];
  return lane >= 0 ? std::optional<int>(lane) : std::nullopt;
}

double IdmController::desired_speed_of(int agent) const {
  if (agent < 0 || agent >= static_cast<int>(agents_.size()))
    return std::numeric_limits<double>::quiet_NaN();
  return agents_[static_cast<std::size_t>(agent)].desired_speed_mps;
}

int IdmController::leader_of(int agent) const {
  if (agent < 0 || agent >= static_cast<int>(agents_.size())) return -1;
  return agents_[static_cast<std::size_t>(agent)].leader;
}

}  // namespace imapsim
