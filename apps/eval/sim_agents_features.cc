#include "apps/eval/sim_agents_features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "env/collision/collision_checker.h"
#include "env/core/error.h"

namespace imapsim::apps::eval::sim_agents {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// Road-edge grid cell. WOMD road edges are sampled every 0.5 m and the queries are box corners
// on or near the road, so a few metres keep each cell's list short.
constexpr double kEdgeCellM = 8.0;
// How far from a stop point a lane may start or end, or pass, to be tied to it.
constexpr double kSignalLaneToleranceM = 1.0;

double sign_of(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

double segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 d = b - a;
  const double dd = d.dot(d);
  const double t = dd > 0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

// Nearest segment of a polyline to p: (segment index, distance).
std::pair<int, double> nearest_segment(const std::vector<Vec2>& line, Vec2 p) {
  int best = 0;
  double best_d = kInf;
  for (int i = 0; i + 1 < static_cast<int>(line.size()); ++i) {
    const double d = segment_distance(p, line[i], line[i + 1]);
    if (d < best_d) best_d = d, best = i;
  }
  if (line.size() == 1) best_d = (p - line[0]).norm();
  return {best, best_d};
}

bool is_red(SignalState s) { return s == SignalState::kStop || s == SignalState::kArrowStop; }

std::array<Vec2, 4> corners(const Trajectories& tr, int i, int t) {
  const std::size_t k = tr.at(i, t);
  const double c = std::cos(tr.heading[k]), s = std::sin(tr.heading[k]);
  const Vec2 f{0.5 * tr.length[i] * c, 0.5 * tr.length[i] * s};
  const Vec2 l{-0.5 * tr.width[i] * s, 0.5 * tr.width[i] * c};
  const Vec2 o{tr.x[k], tr.y[k]};
  return {o + f + l, o + f - l, o - f - l, o - f + l};
}

OrientedBox box_of(const Trajectories& tr, int i, int t) {
  const std::size_t k = tr.at(i, t);
  return OrientedBox{{tr.x[k], tr.y[k]}, std::cos(tr.heading[k]), std::sin(tr.heading[k]), tr.length[i], tr.width[i]};
}

// Central-difference speed (m/s) and heading change per step (rad) over the whole window; NaN
// where a neighbour is outside the window or invalid.
void first_differences(const Trajectories& tr, int i, std::vector<double>& speed, std::vector<double>& dh_step,
                       double dt) {
  const int T = tr.num_steps;
  speed.assign(T, kNaN);
  dh_step.assign(T, kNaN);
  for (int t = 1; t + 1 < T; ++t) {
    const std::size_t a = tr.at(i, t - 1), b = tr.at(i, t + 1);
    if (!tr.valid[a] || !tr.valid[b]) continue;
    speed[t] = std::hypot(tr.x[b] - tr.x[a], tr.y[b] - tr.y[a]) / (2.0 * dt);
    dh_step[t] = wrap_angle(tr.heading[b] - tr.heading[a]) / 2.0;
  }
}

}  // namespace

void Trajectories::resize(int objects, int steps) {
  num_objects = objects, num_steps = steps;
  const std::size_t n = static_cast<std::size_t>(objects) * static_cast<std::size_t>(steps);
  x.assign(n, 0.0), y.assign(n, 0.0), heading.assign(n, 0.0), valid.assign(n, 0);
  length.assign(objects, 0.0), width.assign(objects, 0.0);
}

Trajectories logged_trajectories(const Scenario& scenario, std::span<const int> tracks, int num_steps) {
  Trajectories tr;
  tr.resize(static_cast<int>(tracks.size()), num_steps);
  for (int i = 0; i < tr.num_objects; ++i) {
    const Track& track = scenario.tracks.at(tracks[i]);
    tr.length[i] = track.length_m, tr.width[i] = track.width_m;
    for (int t = 0; t < num_steps; ++t) {
      if (!track.valid_at(t)) continue;
      const std::size_t k = tr.at(i, t);
      tr.x[k] = track.position_m[t].x, tr.y[k] = track.position_m[t].y;
      tr.heading[k] = track.heading_rad[t];
      tr.valid[k] = 1;
    }
  }
  return tr;
}

// ---------------------------------------------------------------- road edges

RoadEdges::RoadEdges(const RoadGraph& roads) {
  for (int index : roads.of_type(RoadType::kRoadEdge)) {
    const auto& pts = roads.polylines()[index].points_m;
    std::vector<Vec2> line;
    for (const Vec2& p : pts)
      if (line.empty() || !(line.back() == p)) line.push_back(p);
    if (line.size() < 2) continue;
    const Vec2 d = pts.front() - pts.back();
    cyclic_.push_back(d.dot(d) < 1.0);  // WOSAC's tolerance for a closed feature: 1 m^2
    polylines_.push_back(std::move(line));
  }
  // Chunks of consecutive segments with their bounding boxes: a query skips every chunk whose box
  // is farther than the best segment found so far.
  constexpr int kChunkSegments = 16;
  for (int k = 0; k < static_cast<int>(polylines_.size()); ++k) {
    const int segments = static_cast<int>(polylines_[k].size()) - 1;
    for (int first = 0; first < segments; first += kChunkSegments) {
      Chunk c{k, first, std::min(segments, first + kChunkSegments), {kInf, kInf}, {-kInf, -kInf}};
      for (int i = c.first; i <= c.last; ++i) {
        const Vec2 p = polylines_[k][i];
        c.lo = {std::min(c.lo.x, p.x), std::min(c.lo.y, p.y)};
        c.hi = {std::max(c.hi.x, p.x), std::max(c.hi.y, p.y)};
      }
      chunks_.push_back(c);
    }
  }
}

double RoadEdges::sign_at(int k, int i, Vec2 p) const {
  const auto& line = polylines_[k];
  const int last = static_cast<int>(line.size()) - 2;  // last segment index
  auto dir = [&](int s) { return line[s + 1] - line[s]; };
  auto side = [&](int s) { return sign_of((p - line[s]).cross(dir(s))); };  // > 0: right of segment s
  const Vec2 d = dir(i);
  const double rel_t = (p - line[i]).dot(d) / d.dot(d);
  const double n = side(i);
  if (rel_t >= 0.0 && rel_t < 1.0) return n;
  if (rel_t < 0.0) {
    const double n_prior = i > 0 ? side(i - 1) : (cyclic_[k] ? side(last) : n);
    const bool convex = dir(i > 0 ? i - 1 : last).cross(d) > 0.0;  // WOSAC pads with the last segment
    return convex ? std::max(n, n_prior) : std::min(n, n_prior);
  }
  const double n_next = i < last ? side(i + 1) : (cyclic_[k] ? side(0) : n);
  const bool convex = d.cross(dir(i < last ? i + 1 : 0)) > 0.0;
  return convex ? std::max(n, n_next) : std::min(n, n_next);
}

double RoadEdges::signed_distance(Vec2 p) const {
  if (polylines_.empty()) return kFarDistanceM;
  auto box_distance = [&](const Chunk& c) {
    const double dx = std::max({c.lo.x - p.x, 0.0, p.x - c.hi.x});
    const double dy = std::max({c.lo.y - p.y, 0.0, p.y - c.hi.y});
    return std::hypot(dx, dy);
  };
  double best = kInf;
  int best_k = -1, best_i = -1;
  auto scan = [&](const Chunk& c) {
    for (int i = c.first; i < c.last; ++i) {
      const double d = segment_distance(p, polylines_[c.polyline][i], polylines_[c.polyline][i + 1]);
      // Ties go to the first polyline and segment in file order, as WOSAC's argmin does.
      if (d < best || (d == best && (c.polyline < best_k || (c.polyline == best_k && i < best_i))))
        best = d, best_k = c.polyline, best_i = i;
    }
  };
  // Start with the nearest chunk so that most others are skipped by their box.
  std::size_t nearest = 0;
  double nearest_box = kInf;
  for (std::size_t j = 0; j < chunks_.size(); ++j) {
    const double b = box_distance(chunks_[j]);
    if (b < nearest_box) nearest_box = b, nearest = j;
  }
  scan(chunks_[nearest]);
  for (std::size_t j = 0; j < chunks_.size(); ++j)
    if (j != nearest && box_distance(chunks_[j]) <= best) scan(chunks_[j]);
  return sign_at(best_k, best_i, p) * best;
}

// ---------------------------------------------------------------- traffic lights

SignalFences::SignalFences(const Scenario& scenario) {
  const RoadGraph& roads = scenario.road_graph;
  std::vector<std::int64_t> lane_ids;
  for (int index : roads.of_type(RoadType::kLane)) {
    const auto& pts = roads.polylines()[index].points_m;
    if (pts.empty()) continue;
    lanes_.push_back(pts);
    lane_ids.push_back(roads.polylines()[index].id);
  }
  auto direction_at = [&](int lane, Vec2 p) {
    const auto& line = lanes_[lane];
    if (line.size() < 2) return Vec2{1.0, 0.0};
    const int s = nearest_segment(line, p).first;
    const Vec2 d = line[s + 1] - line[s];
    const double n = d.norm();
    return n > 0 ? (1.0 / n) * d : Vec2{1.0, 0.0};
  };
  for (const TrafficLight& light : scenario.traffic_lights) {
    int exact_lane = -1;
    for (int l = 0; l < static_cast<int>(lanes_.size()); ++l)
      if (lane_ids[l] == light.lane_id && nearest_segment(lanes_[l], light.stop_point_m).second <= kSignalLaneToleranceM)
        exact_lane = l;
    if (exact_lane >= 0) {
      fences_.push_back({light.stop_point_m, direction_at(exact_lane, light.stop_point_m), {exact_lane}, {light.state}, false});
      ++exact_;
      continue;
    }
    std::vector<int> tied;
    for (int l = 0; l < static_cast<int>(lanes_.size()); ++l)
      if ((lanes_[l].front() - light.stop_point_m).norm() <= kSignalLaneToleranceM ||
          (lanes_[l].back() - light.stop_point_m).norm() <= kSignalLaneToleranceM)
        tied.push_back(l);
    if (tied.empty()) {
      ++untied_;
      continue;
    }
    ++by_position_;
    // Signals tied by position share one fence per stop point (their lanes cannot be told apart).
    auto same = std::find_if(fences_.begin(), fences_.end(), [&](const Fence& f) {
      return f.by_position && f.lanes == tied;
    });
    if (same != fences_.end()) {
      same->signals.push_back(light.state);
    } else {
      fences_.push_back({light.stop_point_m, direction_at(tied.front(), light.stop_point_m), tied, {light.state}, true});
    }
  }
}

int SignalFences::nearest_lane(Vec2 p) const {
  int best = -1;
  double best_d = kInf;
  for (int l = 0; l < static_cast<int>(lanes_.size()); ++l) {
    const double d = nearest_segment(lanes_[l], p).second;
    if (d < best_d) best_d = d, best = l;
  }
  return best;
}

bool SignalFences::runs_red(Vec2 before, Vec2 now, int step) const {
  int lane = -2;  // computed only when some red fence is crossed: the lane search is the slow part
  for (const Fence& f : fences_) {
    if (!((before - f.stop_m).dot(f.direction) < 0.0 && (now - f.stop_m).dot(f.direction) > 0.0)) continue;
    bool red = true;
    for (const auto& states : f.signals)
      red = red && step >= 0 && step < static_cast<int>(states.size()) && is_red(states[step]);
    if (!red) continue;
    if (lane == -2) lane = nearest_lane(now);
    if (std::find(f.lanes.begin(), f.lanes.end(), lane) != f.lanes.end()) return true;
  }
  return false;
}

// ---------------------------------------------------------------- features

RolloutFeatures compute_features(const Trajectories& tr, const Trajectories& log, std::span<const int> evaluated,
                                 int first_sim_step, const SceneMap& map, double dt) {
  IMAPSIM_CHECK(tr.num_objects == log.num_objects && tr.num_steps == log.num_steps);
  IMAPSIM_CHECK(first_sim_step >= 1 && first_sim_step < tr.num_steps);
  const int T = tr.num_steps, S = T - first_sim_step, N = tr.num_objects;
  RolloutFeatures out;
  out.num_objects = static_cast<int>(evaluated.size());
  out.num_steps = S;
  for (auto& v : out.value) v.assign(static_cast<std::size_t>(out.num_objects) * S, kNaN);
  out.valid.assign(static_cast<std::size_t>(out.num_objects) * S, 0);
  out.ade_m.assign(out.num_objects, kNaN);
  auto value = [&](Feature f) -> std::vector<double>& { return out.value[static_cast<int>(f)]; };

  // Speeds of every object (time to collision needs the followed object's).
  std::vector<std::vector<double>> speed(N), dh(N);
  for (int i = 0; i < N; ++i) first_differences(tr, i, speed[i], dh[i], dt);
  std::vector<double> radius(N);
  for (int i = 0; i < N; ++i) radius[i] = 0.5 * std::hypot(tr.length[i], tr.width[i]);

  std::vector<std::pair<double, int>> candidates;
  for (int e = 0; e < out.num_objects; ++e) {
    const int i = evaluated[e];
    IMAPSIM_CHECK(i >= 0 && i < N);
    for (int s = 0; s < S; ++s) {
      const int t = first_sim_step + s;
      const std::size_t o = out.at(e, s), k = tr.at(i, t);
      out.valid[o] = tr.valid[k];
      // Kinematics.
      value(Feature::kLinearSpeed)[o] = speed[i][t];
      value(Feature::kAngularSpeed)[o] = dh[i][t] / dt;
      if (t + 1 < T) {
        value(Feature::kLinearAcceleration)[o] = (speed[i][t + 1] - speed[i][t - 1]) / (2.0 * dt);
        const double d2h = wrap_angle(dh[i][t + 1] - dh[i][t - 1]) / 2.0;
        value(Feature::kAngularAcceleration)[o] = d2h / (dt * dt);
      }
      if (!tr.valid[k]) {
        value(Feature::kDistanceToNearestObject)[o] = kFarDistanceM;
        value(Feature::kCollision)[o] = 0.0;
        value(Feature::kTimeToCollision)[o] = kMaxTimeToCollisionS;
        value(Feature::kDistanceToRoadEdge)[o] = -kFarDistanceM;
        value(Feature::kOffroad)[o] = 0.0;
        value(Feature::kTrafficLightViolation)[o] = 0.0;
        continue;
      }
      const Vec2 p{tr.x[k], tr.y[k]};
      // Nearest object: exact box distances, nearest centres first, until no box can be closer.
      candidates.clear();
      for (int j = 0; j < N; ++j) {
        if (j == i || !tr.valid[tr.at(j, t)]) continue;
        const double centre = std::hypot(tr.x[tr.at(j, t)] - p.x, tr.y[tr.at(j, t)] - p.y);
        candidates.push_back({centre - radius[i] - radius[j], j});
      }
      std::sort(candidates.begin(), candidates.end());
      double nearest = kFarDistanceM;
      const OrientedBox me = box_of(tr, i, t);
      for (const auto& [bound, j] : candidates) {
        if (bound >= nearest) break;
        nearest = std::min(nearest, box_distance(me, box_of(tr, j, t)));
      }
      value(Feature::kDistanceToNearestObject)[o] = nearest;
      value(Feature::kCollision)[o] = nearest < 0.0 ? 1.0 : 0.0;

      // Time to collision with the object followed: the nearest box ahead, overlapping the
      // object's straight trail laterally and heading the same way (WOSAC's following rules).
      const double h = tr.heading[k], c = std::cos(h), sn = std::sin(h);
      double ahead = kInf;
      int followed = -1;
      for (int j = 0; j < N; ++j) {
        const std::size_t kj = tr.at(j, t);
        if (j == i || !tr.valid[kj]) continue;
        // Headings are compared wrapped: WOSAC subtracts raw headings, which only matters where a
        // heading crosses +-pi (our unicycle integrates yaw without wrapping it).
        const double yaw_diff = std::abs(wrap_angle(tr.heading[kj] - h));
        if (yaw_diff > kFollowMaxHeadingDiffRad) continue;
        const double dc = std::abs(std::cos(yaw_diff)), ds = std::abs(std::sin(yaw_diff));
        const double long_offset = 0.5 * tr.length[j] * dc + 0.5 * tr.width[j] * ds;
        const double lat_offset = 0.5 * tr.length[j] * ds + 0.5 * tr.width[j] * dc;
        const Vec2 rel{tr.x[kj] - p.x, tr.y[kj] - p.y};
        const double along = c * rel.x + sn * rel.y, across = -sn * rel.x + c * rel.y;
        const double long_distance = along - 0.5 * tr.length[i] - long_offset;
        const double lat_overlap = std::abs(across) - 0.5 * tr.width[i] - lat_offset;
        if (!(long_distance > 0.0 && lat_overlap < 0.0)) continue;
        if (!(lat_overlap < -kFollowSmallOverlapM || yaw_diff <= kFollowSmallOverlapHeadingDiffRad)) continue;
        if (long_distance < ahead) ahead = long_distance, followed = j;
      }
      double ttc = kMaxTimeToCollisionS;
      if (followed >= 0) {
        const double closing = speed[i][t] - speed[followed][t];  // NaN off the window's ends
        if (closing > 0.0) ttc = std::min(ahead / closing, kMaxTimeToCollisionS);
      }
      value(Feature::kTimeToCollision)[o] = ttc;

      // Road edge: the most offroad corner.
      double edge = -kInf;
      for (const Vec2& q : corners(tr, i, t)) edge = std::max(edge, map.edges.signed_distance(q));
      if (map.edges.empty()) edge = -kFarDistanceM;
      value(Feature::kDistanceToRoadEdge)[o] = edge;
      value(Feature::kOffroad)[o] = edge > 0.0 ? 1.0 : 0.0;

      const std::size_t kb = tr.at(i, t - 1);
      value(Feature::kTrafficLightViolation)[o] =
          tr.valid[kb] && map.fences.runs_red({tr.x[kb], tr.y[kb]}, p, t) ? 1.0 : 0.0;
    }
    // ADE over the log-valid steps of the whole window (history included, error 0 there).
    int log_steps = 0;
    double sum = 0.0;
    for (int t = 0; t < T; ++t) {
      const std::size_t k = log.at(i, t);
      if (!log.valid[k]) continue;
      ++log_steps;
      if (t >= first_sim_step && tr.valid[k]) sum += std::hypot(tr.x[k] - log.x[k], tr.y[k] - log.y[k]);
    }
    if (log_steps > 0) out.ade_m[e] = sum / log_steps;
  }
  return out;
}

}  // namespace imapsim::apps::eval::sim_agents
