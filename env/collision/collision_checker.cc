// FCL 0.7 behind CollisionChecker. The only file that sees FCL types.
//
// How 2-D is made out of FCL's 3-D (DESIGN.md section 8):
// - Every box (agents and road-edge segments) is an fcl::Box of the same z-extent kZExtentM,
//   centred at z = 0 and rotated about z only. Overlap in z is then always full, so boxes
//   intersect in 3-D exactly when their footprints intersect, the closest points of separated
//   boxes lie at the same height (3-D gap = 2-D gap), and the 3-D penetration depth is the 2-D
//   one as long as it stays below kZExtentM.
// - Box-box collision goes to FCL's boxBox2 (a separating-axis test, exact for face axes).
//   FCL counts touching as intersecting and reports per-contact-point depths; we call a pair
//   colliding only when the deepest contact point penetrates by more than kTouchToleranceM.
// - Distances use the GST_INDEP solver: the default libccd one is wrong for some box-box
//   offsets in FCL 0.7 (FCL issue 508). A penetration depth is the deepest contact point of
//   FCL's box-box routine, which is what fcl::distance with enable_signed_distance returns for
//   GST_INDEP too; we do not call that path because it asserts on touching boxes. Tests check
//   the depth against the exact 2-D minimum translation distance.
// - A moved object needs a fresh AABB and the manager's update(), or overlaps are missed;
//   collide() does not clear its result object, so every narrow-phase call clears it first.
// - CollisionObject::computeAABB() of a rotated object is the cube around the bounding sphere
//   of its local AABB, z included: a 5 m car with our z-extent gets an 11 m cube and a 0.5 m
//   edge segment a 10 m one, which ruins broad-phase pruning (4x slower at 36 agents). We set
//   the tight AABB of the rotated box ourselves (TightObject::set_box_pose).
// - Road edges are one thin box per segment. Thin boxes rather than a BVHModel of vertical
//   triangles because box-box goes through FCL's exact SAT routine (fast, no iteration, no
//   tolerance of its own) and agent-edge tests then share the agent-agent code path. The
//   static DynamicAABBTree holds chunks of kSegmentsPerChunk consecutive segments (fewer
//   leaves to walk); the agents' tree is walked against it (tree-vs-tree, which measured
//   2.6x cheaper than one query per agent).
// - Speed: the AABB trees prune to candidate pairs, a 4-axis separation filter drops the
//   candidates that are clearly apart (see clearly_apart), and FCL's narrow phase decides every
//   remaining pair. On a WOMD scene with 36 agents one step of update + pairs + offroad is
//   about 33k instructions, most of it FCL's tree refit, traversal and the narrow phase of the
//   pairs that really overlap (parked cars across road edges are common in the logs).
#include "env/collision/collision_checker.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include "env/core/error.h"

namespace imapsim {
namespace {

// Tall enough that no 2-D penetration in traffic comes near it, small enough to keep the
// 3-D AABBs and GJK well conditioned.
constexpr double kZExtentM = 10.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kAabbMarginM = 1e-6;
using BroadPhase = fcl::DynamicAABBTreeCollisionManagerd;
// Road-edge segments per static broad-phase leaf. WOMD samples edges every 0.5 m, so one
// leaf spans about 8 m. Measured (callgrind, offroad() for 36 agents of a WOMD scene, in
// instructions per step): 1 segment 19.7k, 4: 16.5k, 8: 15.8k, 16: 14.6k, 32: 21.7k.
constexpr int kSegmentsPerChunk = 16;
// Pruning bound handed to FCL's distance traversal once a pair overlaps: AABB distances of
// 0 stay below it, so every AABB-overlapping candidate (which may penetrate deeper) is visited.
constexpr double kOverlapPruneBound = 1e-12;

// A collision object whose world AABB we compute (see the note on computeAABB above).
class TightObject : public fcl::CollisionObjectd {
 public:
  using fcl::CollisionObjectd::CollisionObjectd;
  // Sets the transform and the exact AABB of the z-rotated box (half sizes hx, hy, hz).
  void set_box_pose(const fcl::Transform3d& tf, double hx, double hy, double hz) {
    setTransform(tf);
    const double c = std::abs(tf.linear()(0, 0)), s = std::abs(tf.linear()(1, 0));
    // The margin only guards against rounding: the narrow phase decides, never the AABB.
    const double ex = hx * c + hy * s + kAabbMarginM, ey = hx * s + hy * c + kAabbMarginM;
    const fcl::Vector3d p = tf.translation();
    aabb.min_ << p.x() - ex, p.y() - ey, -hz - kAabbMarginM;
    aabb.max_ << p.x() + ex, p.y() + ey, hz + kAabbMarginM;
  }
};

// sqrt rather than std::hypot: hypot's overflow care costs ~20 ns a call, a third of update().
double heading_norm(const OrientedBox& box) {
  return std::sqrt(box.cos_heading * box.cos_heading + box.sin_heading * box.sin_heading);
}

fcl::Transform3d box_transform(const OrientedBox& box) {
  // Normalise defensively: FCL needs an orthonormal rotation, and the pair the dynamics
  // keeps is unit length only up to rounding.
  const double norm = heading_norm(box);
  const double c = box.cos_heading / norm, s = box.sin_heading / norm;
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  tf.translation() << box.center_m.x, box.center_m.y, 0.0;
  return tf;
}

void check_box(const OrientedBox& box, const char* what, int index) {
  const double norm = heading_norm(box);
  IMAPSIM_CHECK(std::isfinite(box.center_m.x) && std::isfinite(box.center_m.y), what, " ", index,
                ": centre (", box.center_m.x, ", ", box.center_m.y, ") is not finite");
  IMAPSIM_CHECK(std::isfinite(norm) && norm > 1e-6, what, " ", index, ": heading (cos ",
                box.cos_heading, ", sin ", box.sin_heading, ") is not a direction");
  // Zero is allowed (a segment or a point): WOMD has agents of size 0.
  IMAPSIM_CHECK(box.length_m >= 0.0 && box.width_m >= 0.0 && std::isfinite(box.length_m) &&
                    std::isfinite(box.width_m),
                what, " ", index, ": size ", box.length_m, " x ", box.width_m, " m is negative or not finite");
}

fcl::CollisionRequestd make_collision_request() {
  // boxBox2 yields at most 4 contact points after culling; ask for all to find the deepest.
  fcl::CollisionRequestd request(/*num_max_contacts=*/8, /*enable_contact=*/true);
  request.gjk_solver_type = fcl::GST_INDEP;
  return request;
}

fcl::DistanceRequestd make_distance_request() {
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_INDEP;
  request.enable_nearest_points = false;
  return request;
}

// The order in which a pair goes to FCL. boxBox2 takes its contact reference face from
// either box, and with a zero-size box (a point) as reference it reports depth 0 for a point
// inside the other box; its results may also differ in the last bits between the two orders.
// So the larger footprint goes first (ties: the lower user-data tag), which makes every
// result independent of the order in which the broad phase hands pairs over.
double footprint_area(const fcl::CollisionObjectd& o) {
  const auto& side = static_cast<const fcl::Boxd&>(*o.collisionGeometry()).side;
  return side[0] * side[1];
}
std::pair<const fcl::CollisionObjectd*, const fcl::CollisionObjectd*> canonical_order(
    const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  const double area_a = footprint_area(a), area_b = footprint_area(b);
  const bool swap = area_b > area_a ||
                    (area_b == area_a && reinterpret_cast<std::intptr_t>(b.getUserData()) <
                                             reinterpret_cast<std::intptr_t>(a.getUserData()));
  return swap ? std::make_pair(&b, &a) : std::make_pair(&a, &b);
}

// Reused request/result objects for the narrow phase (collide() appends to its result).
struct NarrowPhase {
  fcl::CollisionRequestd collision_request = make_collision_request();
  fcl::CollisionResultd collision_result;
  fcl::DistanceRequestd distance_request = make_distance_request();
  fcl::DistanceResultd distance_result;

  // Deepest contact-point penetration (>= 0), or -1 when FCL reports no contact at all.
  // (This is also what fcl::distance with enable_signed_distance returns for GST_INDEP, but
  // that path asserts on touching boxes, whose contact depths are all 0.)
  double penetration_depth(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
    const auto [first, second] = canonical_order(a, b);
    collision_result.clear();
    if (fcl::collide(first, second, collision_request, collision_result) == 0) return -1.0;
    double depth = 0.0;
    for (std::size_t k = 0; k < collision_result.numContacts(); ++k)
      depth = std::max(depth, collision_result.getContact(k).penetration_depth);
    return depth;
  }

  // True when the objects penetrate by more than kTouchToleranceM.
  bool penetrate(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
    return penetration_depth(a, b) > kTouchToleranceM;
  }

  // Gap when apart; when overlapping, -penetration depth (signed) or 0 (unsigned).
  double distance(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b, bool signed_distance) {
    const auto [first, second] = canonical_order(a, b);
    distance_result.clear();
    const double d = fcl::distance(first, second, distance_request, distance_result);
    if (d > 0.0) return d;
    if (!signed_distance) return 0.0;
    return -std::max(penetration_depth(a, b), 0.0);
  }
};

// User data of a collision object: agent index i >= 0, or road-edge segment s as -(s + 1).
void* tag_agent(int i) { return reinterpret_cast<void*>(static_cast<std::intptr_t>(i)); }
void* tag_edge(int s) { return reinterpret_cast<void*>(static_cast<std::intptr_t>(-(s + 1))); }
int tag_of(const fcl::CollisionObjectd* o) {
  return static_cast<int>(reinterpret_cast<std::intptr_t>(o->getUserData()));
}

// Conservative filter in front of FCL's narrow phase. A call to fcl::collide costs about a
// microsecond (dispatch, traversal node, solver, a heap-allocated contact vector), and the AABB
// trees still hand over many pairs that are clearly apart (a parked car beside the curb overlaps
// the AABBs of a dozen edge segments). So each candidate pair is first checked on the four
// in-plane separating axes; a pair separated on one of them by more than the AABB margin can
// neither collide nor touch, and is dropped. Every pair that is not dropped goes to FCL, which
// alone decides collisions: the filter only removes work, never adds a result.
struct Footprint {
  double cx = 0, cy = 0;  // centre
  double ux = 1, uy = 0;  // unit heading
  double hl = 0, hw = 0;  // half length, half width
};

Footprint footprint_of(const OrientedBox& box) {
  const double norm = heading_norm(box);
  return {box.center_m.x, box.center_m.y, box.cos_heading / norm, box.sin_heading / norm,
          0.5 * box.length_m, 0.5 * box.width_m};
}

// Radius of footprint f projected on the unit axis (ax, ay).
double projected_radius(const Footprint& f, double ax, double ay) {
  return f.hl * std::abs(f.ux * ax + f.uy * ay) + f.hw * std::abs(f.ux * ay - f.uy * ax);
}

bool separated_on(const Footprint& a, const Footprint& b, double ax, double ay) {
  const double gap = std::abs((b.cx - a.cx) * ax + (b.cy - a.cy) * ay);
  return gap > projected_radius(a, ax, ay) + projected_radius(b, ax, ay) + kAabbMarginM;
}

bool clearly_apart(const Footprint& a, const Footprint& b) {
  return separated_on(a, b, a.ux, a.uy) || separated_on(a, b, -a.uy, a.ux) ||
         separated_on(a, b, b.ux, b.uy) || separated_on(a, b, -b.uy, b.ux);
}

// The other side of the filter: a pair whose overlap on every one of the four axes exceeds the
// touch tolerance by kClearOverlapM penetrates, with no need to ask FCL. For two rectangles those
// axes are all the candidate separating axes, so the smallest overlap is the exact 2-D
// penetration depth; FCL's box-box depth agrees with it to about 1e-5 m (the tests' tolerance),
// so only pairs within 0.1 mm of the tolerance, where the two could disagree, go to FCL, which
// then decides as before. Parked cars across road edges and stacked logged boxes make these
// pairs, and each costs an fcl::collide otherwise.
constexpr double kClearOverlapM = 1e-4;

double overlap_on(const Footprint& a, const Footprint& b, double ax, double ay) {
  return projected_radius(a, ax, ay) + projected_radius(b, ax, ay) -
         std::abs((b.cx - a.cx) * ax + (b.cy - a.cy) * ay);
}

bool clearly_penetrating(const Footprint& a, const Footprint& b) {
  const double need = kTouchToleranceM + kClearOverlapM;
  return overlap_on(a, b, a.ux, a.uy) > need && overlap_on(a, b, -a.uy, a.ux) > need &&
         overlap_on(a, b, b.ux, b.uy) > need && overlap_on(a, b, -b.uy, b.ux) > need;
}

}  // namespace

struct RoadEdgeGeometry::Impl {
  // Static road-edge segments (not registered anywhere: narrow phase only) and the chunks of
  // up to kSegmentsPerChunk consecutive segments whose AABBs the static manager holds.
  std::vector<std::unique_ptr<TightObject>> edge_objects;
  std::vector<Footprint> edge_footprints;
  std::vector<std::unique_ptr<TightObject>> chunk_objects;
  std::vector<std::pair<int, int>> chunk_segments;  // [first, last) into edge_objects
  BroadPhase edge_manager;

  // FCL's tree-vs-tree collide() takes the other manager by non-const pointer but only reads
  // it (it walks both trees), which is what lets checkers share one geometry.
  BroadPhase* manager() const { return const_cast<BroadPhase*>(&edge_manager); }
};

RoadEdgeGeometry::RoadEdgeGeometry(const RoadGraph& roads) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  for (int index : roads.of_type(RoadType::kRoadEdge)) {
    const auto& points = roads.polylines()[index].points_m;
    int chunk_first = static_cast<int>(m.edge_objects.size());
    for (std::size_t k = 0; k + 1 < points.size(); ++k) {
      const Vec2 a = points[k], b = points[k + 1];
      const Vec2 d = b - a;
      const double length = d.norm();
      if (length > 1e-9) {  // repeated points carry no edge
        OrientedBox box;
        box.center_m = 0.5 * (a + b);
        box.cos_heading = d.x / length;
        box.sin_heading = d.y / length;
        box.length_m = length;
        box.width_m = kRoadEdgeThicknessM;
        check_box(box, "road-edge segment of polyline", index);
        auto object = std::make_unique<TightObject>(
            std::make_shared<fcl::Boxd>(length, kRoadEdgeThicknessM, kZExtentM));
        object->set_box_pose(box_transform(box), 0.5 * length, 0.5 * kRoadEdgeThicknessM, 0.5 * kZExtentM);
        m.edge_footprints.push_back(footprint_of(box));
        m.edge_objects.push_back(std::move(object));
      }
      const int count = static_cast<int>(m.edge_objects.size());
      const bool last = k + 2 >= points.size();
      if (count > chunk_first && (count - chunk_first == kSegmentsPerChunk || last)) {
        m.chunk_segments.emplace_back(chunk_first, count);
        chunk_first = count;
      }
    }
  }
  // A chunk's object is an axis-aligned box over its segments' AABBs: only the broad phase
  // sees it, the narrow phase always runs on the segments.
  std::vector<fcl::CollisionObjectd*> raw;
  for (std::size_t c = 0; c < m.chunk_segments.size(); ++c) {
    fcl::AABBd bounds = m.edge_objects[m.chunk_segments[c].first]->getAABB();
    for (int e = m.chunk_segments[c].first + 1; e < m.chunk_segments[c].second; ++e)
      bounds += m.edge_objects[e]->getAABB();
    const fcl::Vector3d half = 0.5 * (bounds.max_ - bounds.min_), centre = bounds.center();
    auto object = std::make_unique<TightObject>(
        std::make_shared<fcl::Boxd>(2.0 * half.x(), 2.0 * half.y(), 2.0 * half.z()));
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = centre;
    object->set_box_pose(tf, half.x(), half.y(), half.z());
    object->setUserData(tag_edge(static_cast<int>(c)));
    raw.push_back(object.get());
    m.chunk_objects.push_back(std::move(object));
  }
  m.edge_manager.registerObjects(raw);
  m.edge_manager.setup();
}

RoadEdgeGeometry::~RoadEdgeGeometry() = default;

int RoadEdgeGeometry::num_segments() const { return static_cast<int>(impl_->edge_objects.size()); }

struct CollisionChecker::Impl {
  std::shared_ptr<const RoadEdgeGeometry> road_edges;
  const RoadEdgeGeometry::Impl* edges = nullptr;  // road_edges' internals

  // Agents: one object per agent index; only present ones are registered in agent_manager.
  std::vector<std::unique_ptr<TightObject>> agent_objects;
  std::vector<std::shared_ptr<fcl::Boxd>> agent_shapes;
  std::vector<Footprint> agent_footprints;
  std::vector<std::uint8_t> present;
  std::vector<std::uint8_t> registered;  // per agent object: in agent_manager now
  BroadPhase agent_manager;

  mutable NarrowPhase narrow;

  const fcl::CollisionObjectd& agent(int i, const char* what) const {
    IMAPSIM_CHECK(i >= 0 && i < static_cast<int>(present.size()), what, ": agent ", i,
                  " out of range [0, ", present.size(), ")");
    IMAPSIM_CHECK(present[i], what, ": agent ", i, " is not present");
    return *agent_objects[i];
  }
};

CollisionChecker::CollisionChecker(std::shared_ptr<const RoadEdgeGeometry> road_edges)
    : impl_(std::make_unique<Impl>()) {
  IMAPSIM_CHECK(road_edges != nullptr, "CollisionChecker: no road-edge geometry");
  Impl& m = *impl_;
  m.road_edges = std::move(road_edges);
  m.edges = m.road_edges->impl_.get();
  // FCL re-inserts 10 leaves per update() by default to keep the tree balanced; that was half
  // of update()'s cost at 36 agents, and 2 keeps the traversals as fast (measured with
  // callgrind on a WOMD scene: 34k instead of 39k instructions per step for update + pairs +
  // offroad).
  m.agent_manager.tree_incremental_balance_pass = 2;
}

CollisionChecker::CollisionChecker(const RoadGraph& roads)
    : CollisionChecker(std::make_shared<const RoadEdgeGeometry>(roads)) {}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

int CollisionChecker::num_agents() const { return static_cast<int>(impl_->present.size()); }
int CollisionChecker::num_road_edge_segments() const { return impl_->road_edges->num_segments(); }

void CollisionChecker::update(std::span<const OrientedBox> boxes, std::span<const std::uint8_t> present) {
  IMAPSIM_CHECK(boxes.size() == present.size(), "CollisionChecker::update: ", boxes.size(),
                " boxes but ", present.size(), " presence flags");
  Impl& m = *impl_;
  const std::size_t n = boxes.size();
  while (m.agent_objects.size() < n) {
    auto shape = std::make_shared<fcl::Boxd>(1.0, 1.0, kZExtentM);
    auto object = std::make_unique<TightObject>(shape);
    object->setUserData(tag_agent(static_cast<int>(m.agent_objects.size())));
    m.agent_shapes.push_back(std::move(shape));
    m.agent_objects.push_back(std::move(object));
  }
  m.agent_footprints.resize(n);
  m.present.assign(present.begin(), present.end());

  for (std::size_t i = 0; i < n; ++i) {
    if (!present[i]) continue;
    const OrientedBox& box = boxes[i];
    check_box(box, "agent", static_cast<int>(i));
    fcl::Boxd& shape = *m.agent_shapes[i];
    if (shape.side[0] != box.length_m || shape.side[1] != box.width_m) {
      shape.side << box.length_m, box.width_m, kZExtentM;
      shape.computeLocalAABB();
    }
    // A fresh AABB for every moved box: without it the manager keeps the old one.
    m.agent_objects[i]->set_box_pose(box_transform(box), 0.5 * box.length_m, 0.5 * box.width_m,
                                     0.5 * kZExtentM);
    m.agent_footprints[i] = footprint_of(box);
  }

  // Agents that appear or leave are registered or unregistered one by one (a full rebuild
  // costs more than the few changes of a typical step); then the tree is refitted.
  m.registered.resize(m.agent_objects.size(), 0);
  for (std::size_t i = 0; i < m.agent_objects.size(); ++i) {
    const std::uint8_t want = i < n && present[i] ? 1 : 0;
    if (m.registered[i] == want) continue;
    if (want)
      m.agent_manager.registerObject(m.agent_objects[i].get());
    else
      m.agent_manager.unregisterObject(m.agent_objects[i].get());
    m.registered[i] = want;
  }
  m.agent_manager.update();
}

namespace {

struct PairsData {
  const std::vector<Footprint>* agent_footprints;
  NarrowPhase* narrow;
  std::vector<std::pair<int, int>>* pairs;
};

bool pairs_callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
  auto& data = *static_cast<PairsData*>(cdata);
  int i = tag_of(o1), j = tag_of(o2);
  if (i == j) return false;
  const Footprint &a = (*data.agent_footprints)[i], &b = (*data.agent_footprints)[j];
  if (clearly_apart(a, b)) return false;
  if (clearly_penetrating(a, b) || data.narrow->penetrate(*o1, *o2))
    data.pairs->emplace_back(std::min(i, j), std::max(i, j));
  return false;  // keep going: we want every pair
}

// The static geometry as the edge callbacks see it.
struct EdgeView {
  const std::vector<std::unique_ptr<TightObject>>* segments;
  const std::vector<Footprint>* footprints;
  const std::vector<std::pair<int, int>>* chunks;
};

// (agent, chunk) from a callback's pair, whichever order FCL hands them over in.
std::pair<int, int> agent_and_chunk(const fcl::CollisionObjectd* o1, const fcl::CollisionObjectd* o2) {
  int a = tag_of(o1), c = tag_of(o2);
  if (a < 0) std::swap(a, c);
  return {a, -c - 1};
}

struct OffroadData {
  const std::vector<std::unique_ptr<TightObject>>* agents;
  const std::vector<Footprint>* agent_footprints;
  EdgeView edges;
  NarrowPhase* narrow;
  std::span<std::uint8_t> out;
};

bool offroad_callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
  auto& data = *static_cast<OffroadData*>(cdata);
  const auto [a, c] = agent_and_chunk(o1, o2);
  const Footprint& agent = (*data.agent_footprints)[a];
  const auto [first, last] = (*data.edges.chunks)[c];
  for (int e = first; e < last && !data.out[a]; ++e) {
    const Footprint& edge = (*data.edges.footprints)[e];
    if (clearly_apart(agent, edge)) continue;
    if (clearly_penetrating(agent, edge) || data.narrow->penetrate(*(*data.agents)[a], *(*data.edges.segments)[e]))
      data.out[a] = 1;
  }
  return false;
}

// Lower bound on the distance between two footprints: the largest gap on the four axes.
double distance_lower_bound(const Footprint& a, const Footprint& b) {
  double bound = 0.0;
  const double axes[4][2] = {{a.ux, a.uy}, {-a.uy, a.ux}, {b.ux, b.uy}, {-b.uy, b.ux}};
  for (const auto& axis : axes) {
    const double gap = std::abs((b.cx - a.cx) * axis[0] + (b.cy - a.cy) * axis[1]) -
                       projected_radius(a, axis[0], axis[1]) - projected_radius(b, axis[0], axis[1]);
    bound = std::max(bound, gap);
  }
  return bound;
}

struct EdgeDistanceData {
  NarrowPhase* narrow;
  const TightObject* query;
  Footprint query_footprint;
  EdgeView edges;
  double best;
};

bool edge_distance_callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata, double& dist) {
  auto& data = *static_cast<EdgeDistanceData*>(cdata);
  const int c = -std::min(tag_of(o1), tag_of(o2)) - 1;
  const auto [first, last] = (*data.edges.chunks)[c];
  for (int e = first; e < last; ++e) {
    if (distance_lower_bound(data.query_footprint, (*data.edges.footprints)[e]) >= data.best) continue;
    data.best = std::min(data.best, data.narrow->distance(*data.query, *(*data.edges.segments)[e], false));
  }
  dist = std::max(data.best, kOverlapPruneBound);
  return data.best <= 0.0;  // crossing: nothing can be nearer
}

struct NearestData {
  NarrowPhase* narrow;
  const fcl::CollisionObjectd* query;
  bool signed_distance;
  double best;
};

bool nearest_callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata, double& dist) {
  auto& data = *static_cast<NearestData*>(cdata);
  if (o1 == o2) return false;
  const fcl::CollisionObjectd* other = o1 == data.query ? o2 : o1;
  if (other == data.query) return false;
  const double d = data.narrow->distance(*data.query, *other, data.signed_distance);
  data.best = std::min(data.best, d);
  dist = std::max(data.best, kOverlapPruneBound);
  return false;
}

}  // namespace

std::vector<std::pair<int, int>> CollisionChecker::overlapping_pairs() const {
  std::vector<std::pair<int, int>> pairs;
  PairsData data{&impl_->agent_footprints, &impl_->narrow, &pairs};
  impl_->agent_manager.collide(&data, pairs_callback);
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

void CollisionChecker::collided(std::span<std::uint8_t> out) const {
  IMAPSIM_CHECK(out.size() == impl_->present.size(), "CollisionChecker::collided: output has ",
                out.size(), " slots for ", impl_->present.size(), " agents");
  std::fill(out.begin(), out.end(), std::uint8_t{0});
  for (const auto& [i, j] : overlapping_pairs()) out[i] = out[j] = 1;
}

void CollisionChecker::offroad(std::span<std::uint8_t> out) const {
  IMAPSIM_CHECK(out.size() == impl_->present.size(), "CollisionChecker::offroad: output has ",
                out.size(), " slots for ", impl_->present.size(), " agents");
  std::fill(out.begin(), out.end(), std::uint8_t{0});
  const RoadEdgeGeometry::Impl& edges = *impl_->edges;
  if (edges.edge_objects.empty()) return;
  OffroadData data{&impl_->agent_objects, &impl_->agent_footprints,
                   {&edges.edge_objects, &edges.edge_footprints, &edges.chunk_segments},
                   &impl_->narrow, out};
  impl_->agent_manager.collide(edges.manager(), &data, offroad_callback);
}

double CollisionChecker::distance(int a, int b) const {
  const auto& oa = impl_->agent(a, "CollisionChecker::distance");
  const auto& ob = impl_->agent(b, "CollisionChecker::distance");
  IMAPSIM_CHECK(a != b, "CollisionChecker::distance: agent ", a, " with itself");
  return impl_->narrow.distance(oa, ob, /*signed_distance=*/true);
}

void CollisionChecker::nearest_agent_distance(std::span<double> out) const {
  const Impl& m = *impl_;
  IMAPSIM_CHECK(out.size() == m.present.size(), "CollisionChecker::nearest_agent_distance: output has ",
                out.size(), " slots for ", m.present.size(), " agents");
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = kInf;
    if (!m.present[i]) continue;
    NearestData data{&m.narrow, m.agent_objects[i].get(), /*signed_distance=*/true, kInf};
    m.agent_manager.distance(m.agent_objects[i].get(), &data, nearest_callback);
    out[i] = data.best;
  }
}

double CollisionChecker::road_edge_distance(int agent) const {
  const Impl& m = *impl_;
  m.agent(agent, "CollisionChecker::road_edge_distance");  // checks the index
  const RoadEdgeGeometry::Impl& edges = *m.edges;
  if (edges.edge_objects.empty()) return kInf;
  EdgeDistanceData data{&m.narrow, m.agent_objects[agent].get(), m.agent_footprints[agent],
                        {&edges.edge_objects, &edges.edge_footprints, &edges.chunk_segments}, kInf};
  edges.edge_manager.distance(m.agent_objects[agent].get(), &data, edge_distance_callback);
  if (data.best <= 0.0) return 0.0;
  // Distances are to the thin rectangle's surface; adding half its thickness makes them
  // exact beside a segment (off the polyline's ends they err by at most that half).
  return data.best + 0.5 * kRoadEdgeThicknessM;
}

bool boxes_overlap(const OrientedBox& a, const OrientedBox& b) {
  check_box(a, "box", 0);
  check_box(b, "box", 1);
  fcl::CollisionObjectd oa(std::make_shared<fcl::Boxd>(a.length_m, a.width_m, kZExtentM), box_transform(a));
  fcl::CollisionObjectd ob(std::make_shared<fcl::Boxd>(b.length_m, b.width_m, kZExtentM), box_transform(b));
  NarrowPhase narrow;
  return narrow.penetrate(oa, ob);
}

double box_distance(const OrientedBox& a, const OrientedBox& b) {
  check_box(a, "box", 0);
  check_box(b, "box", 1);
  fcl::CollisionObjectd oa(std::make_shared<fcl::Boxd>(a.length_m, a.width_m, kZExtentM), box_transform(a));
  fcl::CollisionObjectd ob(std::make_shared<fcl::Boxd>(b.length_m, b.width_m, kZExtentM), box_transform(b));
  NarrowPhase narrow;
  return narrow.distance(oa, ob, /*signed_distance=*/true);
}

}  // namespace imapsim
