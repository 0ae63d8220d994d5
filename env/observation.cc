#include "env/observation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "env/core/error.h"

namespace imapsim {

namespace {

constexpr float kMaxSpeed = 100.0f;  // m/s, far above anything in WOMD
constexpr float kMaxSize = 50.0f;    // m, the longest articulated vehicle is ~25 m

// Agent frame of `s`: rotates world vectors into (forward, left).
struct Frame {
  double x, y, c, s;
  Vec2 point(Vec2 p) const {
    const double dx = p.x - x, dy = p.y - y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
  Vec2 vector(Vec2 v) const { return {c * v.x + s * v.y, -s * v.x + c * v.y}; }
};

float clampf(double v, float lo, float hi) {
  return std::clamp(static_cast<float>(v), lo, hi);
}

}  // namespace

bool BoxSpace::contains(std::span<const float> x) const {
  if (x.size() != low.size()) return false;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!(x[i] >= low[i] && x[i] <= high[i])) return false;  // also rejects NaN
  return true;
}

BoxSpace observation_space(const ObservationConfig& c) {
  BoxSpace space;
  space.shape = {c.size()};
  space.low.reserve(c.size());
  space.high.reserve(c.size());
  auto add = [&](float lo, float hi, int n = 1) {
    for (int i = 0; i < n; ++i) space.low.push_back(lo), space.high.push_back(hi);
  };
  add(0, kMaxSpeed);
  add(0, kMaxSize, 2);
  add(0, 1, kNumAgentTypes);
  const auto ar = static_cast<float>(c.agent_radius_m);
  for (int k = 0; k < c.max_agents; ++k) {
    add(-ar, ar, 2);
    add(-1, 1, 2);
    add(-2 * kMaxSpeed, 2 * kMaxSpeed, 2);
    add(0, kMaxSize, 2);
    add(0, 1, kNumAgentTypes + 1);
  }
  const auto rr = static_cast<float>(c.road_radius_m);
  for (int k = 0; k < c.max_road_points; ++k) {
    add(-rr, rr, 2);
    add(-1, 1, 2);
    add(0, 1, kNumRoadTypes + 1);
  }
  add(0, static_cast<float>(c.lidar_range_m), c.lidar_rays);
  IMAPSIM_CHECK(static_cast<int>(space.low.size()) == c.size());
  return space;
}

BoxSpace action_space(const DynamicsConfig& d) {
  BoxSpace space;
  space.shape = {2};
  space.low = {static_cast<float>(-d.max_accel_mps2), static_cast<float>(-d.max_yaw_rate_radps)};
  space.high = {static_cast<float>(d.max_accel_mps2), static_cast<float>(d.max_yaw_rate_radps)};
  return space;
}

// Road points bucketed in a uniform grid (compressed rows). A query visits cells in order of
// their smallest possible distance to the query point and stops once the cells left cannot beat
// the max_road_points-th nearest point found so far, so it reads about as many points as it
// keeps instead of every point within the radius (dense WOMD lanes put ~10k points within 80 m).
struct ObservationBuilder::RoadIndex {
  struct Point {
    Vec2 p;
    Vec2 dir;
    int type;
  };
  struct CellOffset {
    int dx, dy;
    double lower_bound_m;  // distance from anywhere in the centre cell to anywhere in this cell
  };
  static constexpr double kCell = 5.0;
  std::vector<Point> points;      // sorted by cell
  std::vector<int> cell_start;    // size nx*ny + 1
  std::vector<CellOffset> offsets;  // cells within the radius, by lower bound
  double min_x = 0, min_y = 0;
  int nx = 0, ny = 0;

  RoadIndex(const RoadGraph& graph, double radius_m) {
    std::vector<Point> raw;
    for (const auto& line : graph.polylines()) {
      const auto& pts = line.points_m;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        Vec2 dir{0, 0};
        if (pts.size() > 1) {
          const Vec2 d = i + 1 < pts.size() ? pts[i + 1] - pts[i] : pts[i] - pts[i - 1];
          const double n = d.norm();
          if (n > 0) dir = (1.0 / n) * d;
        }
        raw.push_back({pts[i], dir, static_cast<int>(line.type)});
      }
    }
    if (raw.empty()) return;
    double max_x = -std::numeric_limits<double>::infinity(), max_y = max_x;
    min_x = min_y = std::numeric_limits<double>::infinity();
    for (const auto& q : raw) {
      min_x = std::min(min_x, q.p.x), min_y = std::min(min_y, q.p.y);
      max_x = std::max(max_x, q.p.x), max_y = std::max(max_y, q.p.y);
    }
    nx = static_cast<int>((max_x - min_x) / kCell) + 1;
    ny = static_cast<int>((max_y - min_y) / kCell) + 1;
    std::vector<int> cell_of(raw.size());
    cell_start.assign(static_cast<std::size_t>(nx) * ny + 1, 0);
    for (std::size_t i = 0; i < raw.size(); ++i) {
      cell_of[i] = cell_index(cell_x(raw[i].p.x), cell_y(raw[i].p.y));
      ++cell_start[cell_of[i] + 1];
    }
    for (std::size_t c = 1; c < cell_start.size(); ++c) cell_start[c] += cell_start[c - 1];
    points.resize(raw.size());
    std::vector<int> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < raw.size(); ++i) points[fill[cell_of[i]]++] = raw[i];

    const int k = static_cast<int>(std::ceil(radius_m / kCell)) + 1;
    for (int dy = -k; dy <= k; ++dy)
      for (int dx = -k; dx <= k; ++dx) {
        const double gx = kCell * std::max(0, std::abs(dx) - 1), gy = kCell * std::max(0, std::abs(dy) - 1);
        const double lb = std::hypot(gx, gy);
        if (lb <= radius_m) offsets.push_back({dx, dy, lb});
      }
    std::stable_sort(offsets.begin(), offsets.end(),
                     [](const CellOffset& a, const CellOffset& b) { return a.lower_bound_m < b.lower_bound_m; });
  }
  int cell_x(double x) const { return std::clamp(static_cast<int>((x - min_x) / kCell), 0, nx - 1); }
  int cell_y(double y) const { return std::clamp(static_cast<int>((y - min_y) / kCell), 0, ny - 1); }
  int cell_index(int ix, int iy) const { return iy * nx + ix; }

  // Indices of the (at most) `max_points` nearest points within `radius_m` of p, unordered.
  // Keys pack (float distance^2, index) into one integer: non-negative floats order like their
  // bit patterns, so selecting on the key selects by distance with ties broken by index.
  void nearest(Vec2 p, double radius_m, int max_points, std::vector<std::uint64_t>& out) const {
    out.clear();
    if (points.empty() || max_points <= 0) return;
    // Offsets are relative to p's cell; p may lie outside the grid, so unclamped cell coordinates.
    const int px = static_cast<int>(std::floor((p.x - min_x) / kCell));
    const int py = static_cast<int>(std::floor((p.y - min_y) / kCell));
    float cutoff2 = static_cast<float>(radius_m * radius_m);
    bool tightened = false;
    for (const CellOffset& o : offsets) {
      if (o.lower_bound_m * o.lower_bound_m > cutoff2) break;
      const int ix = px + o.dx, iy = py + o.dy;
      if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) continue;
      const int c = cell_index(ix, iy);
      for (int i = cell_start[c]; i < cell_start[c + 1]; ++i) {
        const double dx = points[i].p.x - p.x, dy = points[i].p.y - p.y;
        const auto d2 = static_cast<float>(dx * dx + dy * dy);
        if (d2 <= cutoff2) out.push_back(key(d2, i));
      }
      // Once there are enough points, the max_points-th distance bounds what later cells can add.
      if (!tightened && out.size() >= static_cast<std::size_t>(max_points)) {
        select(out, max_points);
        cutoff2 = distance2(out[max_points - 1]);
        tightened = true;
      }
    }
    select(out, max_points);
  }
  static std::uint64_t key(float d2, int index) {
    std::uint32_t bits;
    std::memcpy(&bits, &d2, sizeof bits);
    return (static_cast<std::uint64_t>(bits) << 32) | static_cast<std::uint32_t>(index);
  }
  static float distance2(std::uint64_t k) {
    const auto bits = static_cast<std::uint32_t>(k >> 32);
    float d2;
    std::memcpy(&d2, &bits, sizeof d2);
    return d2;
  }
  static int index_of(std::uint64_t k) { return static_cast<int>(k & 0xffffffffu); }
  static void select(std::vector<std::uint64_t>& keys, int n) {
    if (static_cast<int>(keys.size()) <= n) return;
    std::nth_element(keys.begin(), keys.begin() + (n - 1), keys.end());
    keys.resize(n);
  }
};

ObservationBuilder::ObservationBuilder(const Scenario& scenario, const ObservationConfig& config)
    : scenario_(&scenario), config_(config),
      roads_(std::make_unique<RoadIndex>(scenario.road_graph, config.road_radius_m)) {
  IMAPSIM_CHECK(config.max_agents >= 0 && config.max_road_points >= 0 && config.lidar_rays >= 0);
}
ObservationBuilder::~ObservationBuilder() = default;
ObservationBuilder::ObservationBuilder(ObservationBuilder&&) noexcept = default;
ObservationBuilder& ObservationBuilder::operator=(ObservationBuilder&&) noexcept = default;

void ObservationBuilder::build(const EnvState& state, int index, std::span<const float> ranges,
                               std::span<float> out, ObservationScratch& scratch) const {
  const ObservationConfig& c = config_;
  IMAPSIM_CHECK(static_cast<int>(out.size()) == c.size(), "observation buffer size");
  IMAPSIM_CHECK(static_cast<int>(ranges.size()) == c.lidar_rays, "range buffer size");
  // Each section below zeroes only what it does not write: observations are large (48 KB at the
  // default sizes), and a second full clear costs as much as building them.
  const auto& tracks = scenario_->tracks;
  const AgentState& me = state.agents[index];
  const Frame frame{me.x_m, me.y_m, me.cos_heading, me.sin_heading};
  float* o = out.data();

  std::fill(o, o + kSelfFeatures, 0.0f);
  o[0] = clampf(me.speed_mps, 0, kMaxSpeed);
  o[1] = clampf(tracks[index].length_m, 0, kMaxSize);
  o[2] = clampf(tracks[index].width_m, 0, kMaxSize);
  o[3 + static_cast<int>(tracks[index].type)] = 1.0f;
  o += kSelfFeatures;

  // Nearest agents.
  std::vector<std::pair<double, int>>& near = scratch.near;
  near.clear();
  const double ar2 = c.agent_radius_m * c.agent_radius_m;
  for (int j = 0; j < static_cast<int>(state.agents.size()); ++j) {
    if (j == index || !state.present[j]) continue;
    const double dx = state.agents[j].x_m - me.x_m, dy = state.agents[j].y_m - me.y_m;
    const double d2 = dx * dx + dy * dy;
    if (d2 <= ar2) near.emplace_back(d2, j);
  }
  const std::size_t k = std::min<std::size_t>(near.size(), c.max_agents);
  std::partial_sort(near.begin(), near.begin() + k, near.end());
  const auto ar = static_cast<float>(c.agent_radius_m);
  const Vec2 my_vel{me.speed_mps * me.cos_heading, me.speed_mps * me.sin_heading};
  std::fill(o, o + c.max_agents * kAgentFeatures, 0.0f);
  for (std::size_t n = 0; n < k; ++n) {
    const int j = near[n].second;
    const AgentState& other = state.agents[j];
    float* a = o + n * kAgentFeatures;
    const Vec2 rel = frame.point(other.position());
    const Vec2 vel = frame.vector(Vec2{other.speed_mps * other.cos_heading, other.speed_mps * other.sin_heading} - my_vel);
    a[0] = clampf(rel.x, -ar, ar);
    a[1] = clampf(rel.y, -ar, ar);
    a[2] = clampf(me.cos_heading * other.cos_heading + me.sin_heading * other.sin_heading, -1, 1);
    a[3] = clampf(me.cos_heading * other.sin_heading - me.sin_heading * other.cos_heading, -1, 1);
    a[4] = clampf(vel.x, -2 * kMaxSpeed, 2 * kMaxSpeed);
    a[5] = clampf(vel.y, -2 * kMaxSpeed, 2 * kMaxSpeed);
    a[6] = clampf(tracks[j].length_m, 0, kMaxSize);
    a[7] = clampf(tracks[j].width_m, 0, kMaxSize);
    a[8 + static_cast<int>(tracks[j].type)] = 1.0f;
    a[8 + kNumAgentTypes] = 1.0f;
  }
  o += c.max_agents * kAgentFeatures;

  // Road points within the radius; the nearest max_road_points when there are more.
  std::vector<std::uint64_t>& pts = scratch.road_points;
  roads_->nearest(me.position(), c.road_radius_m, c.max_road_points, pts);
  const auto rrf = static_cast<float>(c.road_radius_m);
  for (std::size_t n = 0; n < pts.size(); ++n) {
    const auto& q = roads_->points[RoadIndex::index_of(pts[n])];
    float* p = o + n * kRoadFeatures;
    std::fill(p + 4, p + kRoadFeatures, 0.0f);
    const Vec2 rel = frame.point(q.p);
    const Vec2 dir = frame.vector(q.dir);
    p[0] = clampf(rel.x, -rrf, rrf);
    p[1] = clampf(rel.y, -rrf, rrf);
    p[2] = clampf(dir.x, -1, 1);
    p[3] = clampf(dir.y, -1, 1);
    p[4 + q.type] = 1.0f;
    p[4 + kNumRoadTypes] = 1.0f;
  }
  std::fill(o + pts.size() * kRoadFeatures, o + c.max_road_points * kRoadFeatures, 0.0f);
  o += c.max_road_points * kRoadFeatures;

  const auto lr = static_cast<float>(c.lidar_range_m);
  for (int i = 0; i < c.lidar_rays; ++i) o[i] = std::clamp(ranges[i], 0.0f, lr);
}

}  // namespace imapsim
