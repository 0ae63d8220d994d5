#include "learning/featurize.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "learning/scene_tensors.h"
#include "learning/torch_unicycle.h"
#include "env/core/error.h"

namespace imapsim::learning {

int light_class(SignalState s) {
  switch (s) {
    case SignalState::kArrowStop: case SignalState::kStop: case SignalState::kFlashingStop: return 0;
    case SignalState::kArrowCaution: case SignalState::kCaution: case SignalState::kFlashingCaution: return 1;
    case SignalState::kArrowGo: case SignalState::kGo: return 2;
    case SignalState::kUnknown: return 3;
  }
  return -1;
}

std::vector<MapSegment> split_map(const RoadGraph& graph, int p) {
  IMAPSIM_CHECK(p >= 2, "points_per_segment must be >= 2, got ", p);
  std::vector<MapSegment> out;
  const auto polylines = graph.polylines();
  for (int pi = 0; pi < static_cast<int>(polylines.size()); ++pi) {
    const auto& pts = polylines[pi].points_m;
    const int n = static_cast<int>(pts.size());
    if (n == 0) continue;
    std::vector<Vec2> dir(pts.size());
    for (int k = 0; k < n; ++k) {
      Vec2 d = n == 1 ? Vec2{} : (k + 1 < n ? pts[k + 1] - pts[k] : pts[k] - pts[k - 1]);
      const double len = d.norm();
      dir[k] = len > 1e-9 ? (1.0 / len) * d : Vec2{};
    }
    // Segments of P points overlapping by one point, so no piece of the line is lost.
    for (int first = 0; first < n; first += p - 1) {
      const int last = std::min(n, first + p);
      MapSegment seg;
      seg.polyline = pi;
      seg.points_m.assign(pts.begin() + first, pts.begin() + last);
      seg.dir.assign(dir.begin() + first, dir.begin() + last);
      Vec2 lo = seg.points_m.front(), hi = lo;
      for (const Vec2& q : seg.points_m)
        lo = {std::min(lo.x, q.x), std::min(lo.y, q.y)}, hi = {std::max(hi.x, q.x), std::max(hi.y, q.y)};
      seg.centre_m = 0.5 * (lo + hi);
      for (const Vec2& q : seg.points_m) seg.radius_m = std::max(seg.radius_m, (q - seg.centre_m).norm());
      out.push_back(std::move(seg));
      if (last == n) break;
    }
  }
  return out;
}

std::vector<int> nearest_others(std::span<const Vec2> positions, std::span<const std::uint8_t> present,
                                int centre, double radius_m) {
  IMAPSIM_CHECK(positions.size() == present.size(), "nearest_others: ", positions.size(), " positions, ",
                present.size(), " flags");
  IMAPSIM_CHECK(centre >= 0 && centre < static_cast<int>(positions.size()), "nearest_others: centre ", centre);
  const Vec2 cpos = positions[centre];
  std::vector<std::pair<double, int>> others;
  for (int i = 0; i < static_cast<int>(positions.size()); ++i) {
    if (i == centre || !present[i]) continue;
    const double d = (positions[i] - cpos).norm();
    if (d <= radius_m) others.push_back({d, i});
  }
  std::sort(others.begin(), others.end());
  std::vector<int> out;
  out.reserve(others.size());
  for (const auto& [d, i] : others) out.push_back(i);
  return out;
}

void put_logged_state(const Track& tr, int t, const Se2& frame, float* s) {
  const Vec2 p = frame.apply(tr.position_m[t]);
  const double h = tr.heading_rad[t] + frame.yaw_rad;
  s[kX] = static_cast<float>(p.x), s[kY] = static_cast<float>(p.y);
  s[kCos] = static_cast<float>(std::cos(h)), s[kSin] = static_cast<float>(std::sin(h));
  s[kSpeed] = static_cast<float>(tr.velocity_mps[t].norm());
}

void put_state(const AgentState& a, const Se2& frame, float* s) {
  const Vec2 p = frame.apply(a.position());
  const Vec2 u = frame.rotate({a.cos_heading, a.sin_heading});
  s[kX] = static_cast<float>(p.x), s[kY] = static_cast<float>(p.y);
  s[kCos] = static_cast<float>(u.x), s[kSin] = static_cast<float>(u.y);
  s[kSpeed] = static_cast<float>(a.speed_mps);
}

bool put_world_state(const WorldView& world, int i, int t, const Se2& frame, float* out) {
  const int start = world.history.front().step;
  if (t >= start && t <= world.now().step) {
    const EnvState& st = world.history[static_cast<std::size_t>(t - start)];
    IMAPSIM_CHECK(st.step == t, "world history: state of step ", st.step, " where step ", t, " was expected");
    if (!st.present[i]) return false;
    put_state(st.agents[i], frame, out);
    return true;
  }
  const Track& tr = world.scenario.tracks[i];
  if (!tr.valid_at(t)) return false;
  put_logged_state(tr, t, frame, out);
  return true;
}

void put_attributes(const Track& tr, float* at) {
  at[0] = static_cast<float>(tr.length_m), at[1] = static_cast<float>(tr.width_m);
  at[2 + static_cast<int>(tr.type)] = 1.0f;
}

std::vector<int> nearest_segments(std::span<const MapSegment> segments, Vec2 centre_m, double radius_m,
                                  int max_segments) {
  std::vector<std::pair<double, int>> near;
  for (int si = 0; si < static_cast<int>(segments.size()); ++si) {
    double best = 1e300;
    for (const Vec2& q : segments[si].points_m) best = std::min(best, (q - centre_m).norm());
    if (best <= radius_m) near.push_back({best, si});
  }
  std::sort(near.begin(), near.end());
  const std::size_t n = std::min<std::size_t>(near.size(), static_cast<std::size_t>(std::max(0, max_segments)));
  std::vector<int> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k] = near[k].second;
  return out;
}

std::string_view to_string(MapSelection m) { return m == MapSelection::kAgents ? "agents" : "centre"; }

std::optional<MapSelection> parse_map_selection(std::string_view name) {
  if (name == "centre") return MapSelection::kCentre;
  if (name == "agents") return MapSelection::kAgents;
  return std::nullopt;
}

std::vector<Vec2> path_anchors(Vec2 p, double heading_rad, double speed_mps) {
  const Vec2 u{std::cos(heading_rad), std::sin(heading_rad)};
  const double v = std::max(0.0, speed_mps);
  return {p, p + (1.5 * v) * u, p + (3.0 * v) * u};
}

std::vector<int> segments_near_agents(std::span<const MapSegment> segments,
                                      std::span<const std::vector<Vec2>> anchors, double radius_m,
                                      int max_segments) {
  const std::size_t budget = static_cast<std::size_t>(std::max(0, max_segments));
  std::vector<std::vector<int>> ranked(anchors.size());
  std::vector<std::pair<double, int>> near;
  for (std::size_t a = 0; a < anchors.size(); ++a) {
    near.clear();
    for (int si = 0; si < static_cast<int>(segments.size()); ++si) {
      const auto& pts = segments[si].points_m;
      if (pts.empty()) continue;
      // The bounding circle first: most of a map is far from any one agent.
      double bound = 1e300;
      for (const Vec2& q : anchors[a]) bound = std::min(bound, (q - segments[si].centre_m).norm());
      if (bound - segments[si].radius_m > radius_m) continue;
      double best = 1e300;
      auto consider = [&](const Vec2& point) {
        for (const Vec2& q : anchors[a]) best = std::min(best, (point - q).norm());
      };
      for (std::size_t k = 0; k < pts.size(); k += 4) consider(pts[k]);
      consider(pts.back());
      if (best <= radius_m) near.push_back({best, si});
    }
    const std::size_t keep = std::min(near.size(), budget);
    std::partial_sort(near.begin(), near.begin() + static_cast<long>(keep), near.end());
    for (std::size_t k = 0; k < keep; ++k) ranked[a].push_back(near[k].second);
  }
  std::vector<int> out;
  std::vector<std::uint8_t> taken(segments.size(), 0);
  for (std::size_t depth = 0; out.size() < budget; ++depth) {
    bool any = false;
    for (std::size_t a = 0; a < ranked.size() && out.size() < budget; ++a) {
      if (depth >= ranked[a].size()) continue;
      any = true;
      const int si = ranked[a][depth];
      if (!taken[si]) taken[si] = 1, out.push_back(si);
    }
    if (!any) break;
  }
  return out;
}

std::vector<int> select_segments(MapSelection selection, std::span<const MapSegment> segments,
                                 std::span<const std::vector<Vec2>> anchors, double radius_m, int max_segments) {
  IMAPSIM_CHECK(!anchors.empty() && !anchors[0].empty(), "select_segments: no anchor for the centre agent");
  if (selection == MapSelection::kCentre) return nearest_segments(segments, anchors[0][0], radius_m, max_segments);
  return segments_near_agents(segments, anchors, radius_m, max_segments);
}

void put_map(const Scenario& sc, std::span<const MapSegment> segments, std::span<const int> chosen,
             const Se2& frame, int light_step, int p, float* points, float* pmask) {
  const auto polylines = sc.road_graph.polylines();
  for (int li = 0; li < static_cast<int>(chosen.size()); ++li) {
    const MapSegment& seg = segments[chosen[li]];
    IMAPSIM_CHECK(static_cast<int>(seg.points_m.size()) <= p, "map segment of ", seg.points_m.size(),
                  " points for ", p, " slots");
    const Polyline& pl = polylines[seg.polyline];
    int light = -1;
    if (pl.type == RoadType::kLane)
      for (const auto& tl : sc.traffic_lights)
        if (tl.lane_id == pl.id && light_step >= 0 && light_step < static_cast<int>(tl.state.size()))
          light = light_class(tl.state[light_step]);
    for (int k = 0; k < static_cast<int>(seg.points_m.size()); ++k) {
      float* f = points + (li * p + k) * kMapPointDim;
      const Vec2 q = frame.apply(seg.points_m[k]);
      const Vec2 u = frame.rotate(seg.dir[k]);
      f[0] = static_cast<float>(q.x), f[1] = static_cast<float>(q.y);
      f[2] = static_cast<float>(u.x), f[3] = static_cast<float>(u.y);
      if (light >= 0) f[4 + light] = 1.0f;
      f[4 + kNumLightClasses + static_cast<int>(pl.type)] = 1.0f;
      pmask[li * p + k] = 1.0f;
    }
  }
}

}  // namespace imapsim::learning
