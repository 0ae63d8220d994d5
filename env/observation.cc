#include "env/observation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "env/core/error.h"
#include "env/observation_kernels.h"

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
  using Point = observation_kernels::RoadPoint;
  struct CellOffset {
    int dx, dy;
    double lower_bound_m;  // distance from anywhere in the centre cell to anywhere in this cell
    double lower_bound2;   // its square
    int delta;             // dy * row length + dx: the cell's index relative to the centre's
  };
  static constexpr double kCell = 5.0;
  std::vector<Point> points;      // sorted by cell
  // Points' coordinates again, contiguous for the scan, and kReadPast zeros past the end (a vector
  // scan reads past a cell's last point and masks those lanes). Key buffers likewise keep
  // kReadPast slots past their live keys, which the kernels may read and write.
  static constexpr std::size_t kReadPast = observation_kernels::kReadPast;
  std::vector<double> xs, ys;
  // A road point's features after its geometry: the type's one-hot code and the present flag.
  static_assert(observation_kernels::kTailFloats == kRoadFeatures - 4);
  float type_tail[kNumRoadTypes][observation_kernels::kTailFloats] = {};
  // The grid has a border of `pad` empty cells on every side, as wide as the farthest offset, so a
  // query inside the grid reads its cells without bounds checks.
  std::vector<int> cell_start;    // size (nx + 2 pad) * (ny + 2 pad) + 1
  std::vector<CellOffset> offsets;  // cells within the radius, by lower bound
  double min_x = 0, min_y = 0;
  int nx = 0, ny = 0, pad = 0, row = 0;  // row: nx + 2 pad

  observation_kernels::Isa isa = observation_kernels::default_isa();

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
    for (int t = 0; t < kNumRoadTypes; ++t) type_tail[t][t] = type_tail[t][kNumRoadTypes] = 1.0f;
    if (raw.empty()) return;
    double max_x = -std::numeric_limits<double>::infinity(), max_y = max_x;
    min_x = min_y = std::numeric_limits<double>::infinity();
    for (const auto& q : raw) {
      min_x = std::min(min_x, q.p.x), min_y = std::min(min_y, q.p.y);
      max_x = std::max(max_x, q.p.x), max_y = std::max(max_y, q.p.y);
    }
    nx = static_cast<int>((max_x - min_x) / kCell) + 1;
    ny = static_cast<int>((max_y - min_y) / kCell) + 1;
    pad = static_cast<int>(std::ceil(radius_m / kCell)) + 1;
    row = nx + 2 * pad;
    std::vector<int> cell_of(raw.size());
    cell_start.assign(static_cast<std::size_t>(row) * (ny + 2 * pad) + 1, 0);
    for (std::size_t i = 0; i < raw.size(); ++i) {
      cell_of[i] = cell_index(cell_x(raw[i].p.x), cell_y(raw[i].p.y));
      ++cell_start[cell_of[i] + 1];
    }
    for (std::size_t c = 1; c < cell_start.size(); ++c) cell_start[c] += cell_start[c - 1];
    points.resize(raw.size());
    std::vector<int> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < raw.size(); ++i) points[fill[cell_of[i]]++] = raw[i];
    xs.assign(points.size() + kReadPast, 0.0);
    ys.assign(points.size() + kReadPast, 0.0);
    for (std::size_t i = 0; i < points.size(); ++i) xs[i] = points[i].p.x, ys[i] = points[i].p.y;

    for (int dy = -pad; dy <= pad; ++dy)
      for (int dx = -pad; dx <= pad; ++dx) {
        const double gx = kCell * std::max(0, std::abs(dx) - 1), gy = kCell * std::max(0, std::abs(dy) - 1);
        const double lb = std::hypot(gx, gy);
        if (lb <= radius_m) offsets.push_back({dx, dy, lb, lb * lb, dy * row + dx});
      }
    std::stable_sort(offsets.begin(), offsets.end(),
                     [](const CellOffset& a, const CellOffset& b) { return a.lower_bound_m < b.lower_bound_m; });
  }
  int cell_x(double x) const { return std::clamp(static_cast<int>((x - min_x) / kCell), 0, nx - 1); }
  int cell_y(double y) const { return std::clamp(static_cast<int>((y - min_y) / kCell), 0, ny - 1); }
  // Of a cell of the unpadded grid (0 <= ix < nx, 0 <= iy < ny), or up to pad cells beyond it.
  int cell_index(int ix, int iy) const { return (iy + pad) * row + ix + pad; }

  // Indices of the (at most) `max_points` nearest points within `radius_m` of p, in scan order,
  // in the first (returned) entries of `buffer`, which is only ever grown, so a reused one is not
  // cleared again. Keys pack (float distance^2, index) into one integer: non-negative floats
  // order like their bit patterns, so the selected set is the max_points smallest keys, by
  // distance with ties broken by index.
  //
  // `bound_m` (<= radius_m) is a guess of the max_points-th nearest distance. Any guess gives
  // the same answer: if at least max_points points lie within it, the nearest max_points all do
  // and only cells within it are read; if not, the query is rerun with the radius. A good guess
  // (the last step's distance plus how far the agent moved) skips almost all of the selection.
  // `within_m` is a guess of a distance that at most max_points points are nearer than (0: none);
  // it only decides how much of the selection is exact work. `reach_m` returns the
  // max_points-th nearest distance (radius_m when fewer points are there).
  std::size_t nearest(Vec2 p, double radius_m, double bound_m, double within_m, int max_points,
                      std::vector<std::uint64_t>& buffer, double& reach_m) const {
    reach_m = radius_m;
    if (points.empty() || max_points <= 0) return 0;
    const std::size_t keep = static_cast<std::size_t>(max_points);
    const float radius2 = static_cast<float>(radius_m * radius_m);
    // A bound below the radius is a guess already near the answer: pruning at keep would only
    // repeat it.
    const bool guessed = bound_m < radius_m;
    std::size_t n = scan(p, std::min(radius2, static_cast<float>(bound_m * bound_m)), guessed ? 2 * keep : keep, keep, buffer);
    if (n < keep && guessed) n = scan(p, radius2, keep, keep, buffer);
    if (n < keep) return n;
    // The selection's copy goes after the keys, each with its kReadPast slots.
    const std::size_t copy_at = n + kReadPast;
    if (buffer.size() < copy_at + n + kReadPast) buffer.resize(copy_at + n + kReadPast);
    std::uint64_t* keys = buffer.data();
    float kth2 = 0;
    if (n == keep) {
      kth2 = distance2(*std::max_element(keys, keys + keep));
    } else {
      // Select on a copy, then keep the chosen keys in scan order (cells nearest first, then
      // along the polyline): that order is a function of p alone, whatever bound was guessed.
      // Keys nearer than `within_m` are all kept when fewer than keep are (it should hold, see
      // the caller): then only the ring beyond it, copied out, needs an exact selection, else the
      // whole set does.
      using observation_kernels::Keep;
      std::uint64_t* copy = keys + copy_at;
      const auto within2 = static_cast<float>(within_m * within_m);
      const std::uint64_t ring_from = observation_kernels::pack_key(within2, 0);
      const std::size_t ring = observation_kernels::copy_keys_if(isa, keys, n, Keep::kAtLeast, ring_from, copy);
      const std::size_t lo = n - ring;
      std::uint64_t kth;  // the keep-th smallest key
      if (lo < keep) {
        std::nth_element(copy, copy + (keep - lo - 1), copy + ring);
        kth = copy[keep - lo - 1];
      } else {
        std::copy(keys, keys + n, copy);
        select_smallest(copy, n, keep, radius2);
        kth = copy[keep - 1];
      }
      const std::size_t m = observation_kernels::copy_keys_if(isa, keys, n, Keep::kAtMost, kth, keys);
      IMAPSIM_CHECK(m == keep);
      kth2 = distance2(kth);
    }
    reach_m = std::sqrt(static_cast<double>(kth2));
    return keep;
  }

  // Keys of the points within sqrt(cutoff2) of p (cells in order of their lower bound) into
  // keys[0, n), returns n. The scan writes every point's key and advances only past those inside
  // the cutoff (no branch per point); once `first_prune` are pending, and again at twice `keep`,
  // prune_to tightens the cutoff.
  std::size_t scan(Vec2 p, float cutoff2, std::size_t first_prune, std::size_t keep,
                   std::vector<std::uint64_t>& buffer) const {
    std::size_t n = 0, prune_at = first_prune;
    // Offsets are relative to p's cell; p may lie outside the grid, so unclamped cell coordinates.
    const int px = static_cast<int>(std::floor((p.x - min_x) / kCell));
    const int py = static_cast<int>(std::floor((p.y - min_y) / kCell));
    // Cells go to the kernel in batches (a cell holds about 6 points, too few to pay for a call
    // each). A batch ends before it could carry n past prune_at, so the pruning comes when it did
    // cell by cell; the cutoff a batch was gathered under may be looser than the pruned one, which
    // costs a few keys, never a different answer.
    constexpr int kBatch = 16;
    observation_kernels::IndexRange batch[kBatch];
    int cells = 0;
    std::size_t batch_points = 0;
    auto flush = [&] {
      // Pruning keeps n near 2 * keep, but cannot when the keep-th key lies in its last bucket.
      if (buffer.size() < n + batch_points + kReadPast)
        buffer.resize(std::max(2 * buffer.size(), n + batch_points + kReadPast));
      std::uint64_t* keys = buffer.data();
      n = observation_kernels::append_keys_within(isa, xs.data(), ys.data(), batch, cells, p, cutoff2, keys, n);
      cells = 0;
      batch_points = 0;
      if (n >= prune_at) {
        n = prune_to(buffer.data(), n, keep, cutoff2);
        prune_at = 2 * keep;
      }
    };
    // The relative margin keeps a point whose rounded distance equals the cutoff.
    double limit2 = cutoff2 * (1.0 + 1e-6);
    auto add = [&](int c) {
      const int begin = cell_start[c], end = cell_start[c + 1];
      if (begin == end) return;
      batch[cells++] = {begin, end};
      batch_points += static_cast<std::size_t>(end - begin);
      if (cells == kBatch || n + batch_points >= prune_at) {
        flush();
        limit2 = cutoff2 * (1.0 + 1e-6);
      }
    };
    if (px >= 0 && py >= 0 && px < nx && py < ny) {
      // Every offset lands in the padded grid.
      const int centre = cell_index(px, py);
      for (const CellOffset& o : offsets) {
        if (o.lower_bound2 > limit2) break;
        add(centre + o.delta);
      }
    } else {
      for (const CellOffset& o : offsets) {
        if (o.lower_bound2 > limit2) break;
        const int ix = px + o.dx, iy = py + o.dy;
        if (ix < -pad || iy < -pad || ix >= nx + pad || iy >= ny + pad) continue;
        add(cell_index(ix, iy));
      }
    }
    if (cells > 0) flush();
    return n;
  }

  // Distance buckets for selection: monotone in d2 (a positive scale, then truncation), so every
  // key of a lower bucket is smaller than every key of a higher one.
  static constexpr int kBuckets = 256;
  static int bucket_of(std::uint64_t k, float scale) {
    return std::min(kBuckets - 1, static_cast<int>(distance2(k) * scale));
  }
  // The bucket holding the keep-th smallest of keys[0, n) (n >= keep, all d2 <= limit2) and the
  // number of keys in lower buckets.
  static std::pair<int, std::size_t> boundary_bucket(const std::uint64_t* keys, std::size_t n, std::size_t keep,
                                                     float scale) {
    std::array<std::uint32_t, kBuckets> count{};
    for (std::size_t i = 0; i < n; ++i) ++count[bucket_of(keys[i], scale)];
    std::size_t below = 0;
    int b = 0;
    while (below + count[b] < keep) below += count[b++];
    return {b, below};
  }
  static float scale_for(float limit2) { return limit2 > 0 ? kBuckets / limit2 : 0.0f; }
  // Drops the keys beyond the boundary bucket's upper edge (none of the keep smallest) and lowers
  // cutoff2 to that edge. Returns the keys left.
  static std::size_t prune_to(std::uint64_t* keys, std::size_t n, std::size_t keep, float& cutoff2) {
    const float scale = scale_for(cutoff2);
    if (scale == 0.0f) return n;
    const int b = boundary_bucket(keys, n, keep, scale).first;
    if (b == kBuckets - 1) return n;
    // The edge is widened by a relative 1e-5 against the rounding of d2 * scale.
    cutoff2 = std::min(cutoff2, static_cast<float>((b + 1) / static_cast<double>(scale) * (1 + 1e-5)));
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      keys[m] = keys[i];
      m += distance2(keys[i]) <= cutoff2;
    }
    return m;
  }
  // Leaves the keep smallest of keys[0, n) in keys[0, keep): the keys of buckets below the
  // boundary are all kept, so only the boundary bucket needs an exact selection.
  static void select_smallest(std::uint64_t* keys, std::size_t n, std::size_t keep, float limit2) {
    const float scale = scale_for(limit2);
    if (scale == 0.0f) {  // every key at distance 0: the index alone decides
      std::nth_element(keys, keys + (keep - 1), keys + n);
      return;
    }
    const auto [b, below] = boundary_bucket(keys, n, keep, scale);
    // Two branchless partitions (a swap every step, the front advancing when the key belongs
    // there): the bucket of a key is as good as random, so a branch on it would mispredict.
    std::size_t lo = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t k = keys[i];
      keys[i] = keys[lo];
      keys[lo] = k;
      lo += bucket_of(k, scale) < b;
    }
    std::size_t hi = lo;
    for (std::size_t i = lo; i < n; ++i) {
      const std::uint64_t k = keys[i];
      keys[i] = keys[hi];
      keys[hi] = k;
      hi += bucket_of(k, scale) == b;
    }
    IMAPSIM_CHECK(lo == below && hi >= keep);
    std::nth_element(keys + lo, keys + (keep - 1), keys + hi);
  }
  static float distance2(std::uint64_t k) {
    const auto bits = static_cast<std::uint32_t>(k >> 32);
    float d2;
    std::memcpy(&d2, &bits, sizeof d2);
    return d2;
  }
};

ObservationBuilder::ObservationBuilder(const Scenario& scenario, const ObservationConfig& config)
    : scenario_(&scenario), config_(config),
      roads_(std::make_unique<RoadIndex>(scenario.road_graph, config.road_radius_m)) {
  IMAPSIM_CHECK(config.max_agents >= 0 && config.max_road_points >= 0 && config.lidar_rays >= 0);
}
ObservationBuilder::~ObservationBuilder() = default;

observation_kernels::Isa ObservationBuilder::kernels() const { return roads_->isa; }

void ObservationBuilder::set_kernels(observation_kernels::Isa isa) {
  IMAPSIM_CHECK(observation_kernels::cpu_runs(isa),
                "ObservationBuilder::set_kernels: this CPU does not run the ", observation_kernels::isa_name(isa),
                " kernels");
  roads_->isa = isa;
}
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
  if (scratch.road_reach.size() < tracks.size()) scratch.road_reach.resize(tracks.size());
  ObservationScratch::RoadReach& reach = scratch.road_reach[index];
  // The distance to the max_road_points-th nearest point changes by no more than the agent
  // moved (triangle inequality), so the last one bounds it on both sides.
  const double moved = reach.distance_m < 0 ? 0 : (me.position() - reach.from).norm();
  const double bound = reach.distance_m < 0 ? c.road_radius_m : reach.distance_m + moved + 1e-3;
  const double within = reach.distance_m < 0 ? 0 : std::max(0.0, reach.distance_m - moved - 1e-3);
  double reach_m = 0;
  const std::size_t num_points = roads_->nearest(me.position(), c.road_radius_m, std::min(bound, c.road_radius_m),
                                                 within, c.max_road_points, pts, reach_m);
  reach = {me.position(), reach_m};
  // The same products and sums as Frame::point and Frame::vector, so the rows are bit for bit
  // theirs (whichever kernel runs).
  observation_kernels::write_road_rows(roads_->isa, roads_->points.data(), pts.data(), num_points, {frame.x, frame.y},
                                       frame.c, frame.s, static_cast<float>(c.road_radius_m), roads_->type_tail, o);
  std::fill(o + num_points * kRoadFeatures, o + c.max_road_points * kRoadFeatures, 0.0f);
  o += c.max_road_points * kRoadFeatures;

  const auto lr = static_cast<float>(c.lidar_range_m);
  for (int i = 0; i < c.lidar_rays; ++i) o[i] = std::clamp(ranges[i], 0.0f, lr);
}

}  // namespace imapsim
