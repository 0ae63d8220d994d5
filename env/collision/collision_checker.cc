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
//   offsets in FCL 0.7 (FCL issue 508). Signed distances use its GJK/EPA.
// - A moved object needs computeAABB() and the manager's update(), or overlaps are missed;
//   collide() does not clear its result object, so every narrow-phase call clears it first.
// - Road edges are one thin box per segment in a static DynamicAABBTree manager. Thin boxes
//   rather than a BVHModel of vertical triangles because box-box goes through FCL's exact
//   SAT routine (fast, no iteration, no tolerance of its own), the agent-edge test then uses
//   the same code path as agent-agent, and the per-segment AABBs let the broad phase prune
//   to the few segments next to an agent.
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
// Pruning bound handed to FCL's distance traversal once a pair overlaps: AABB distances of
// 0 stay below it, so every AABB-overlapping candidate (which may penetrate deeper) is visited.
constexpr double kOverlapPruneBound = 1e-12;

fcl::Transform3d box_transform(const OrientedBox& box) {
  // Normalise defensively: FCL needs an orthonormal rotation, and the pair the dynamics
  // keeps is unit length only up to rounding.
  const double norm = std::hypot(box.cos_heading, box.sin_heading);
  const double c = box.cos_heading / norm, s = box.sin_heading / norm;
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  tf.translation() << box.center_m.x, box.center_m.y, 0.0;
  return tf;
}

void check_box(const OrientedBox& box, const char* what, int index) {
  const double norm = std::hypot(box.cos_heading, box.sin_heading);
  IMAPSIM_CHECK(std::isfinite(box.center_m.x) && std::isfinite(box.center_m.y), what, " ", index,
                ": centre (", box.center_m.x, ", ", box.center_m.y, ") is not finite");
  IMAPSIM_CHECK(std::isfinite(norm) && norm > 1e-6, what, " ", index, ": heading (cos ",
                box.cos_heading, ", sin ", box.sin_heading, ") is not a direction");
  IMAPSIM_CHECK(box.length_m > 0.0 && box.width_m > 0.0 && std::isfinite(box.length_m) &&
                    std::isfinite(box.width_m),
                what, " ", index, ": size ", box.length_m, " x ", box.width_m, " m is not positive");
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
    collision_result.clear();
    if (fcl::collide(&a, &b, collision_request, collision_result) == 0) return -1.0;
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
    distance_result.clear();
    const double d = fcl::distance(&a, &b, distance_request, distance_result);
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

// Cheap exact prune before FCL's narrow phase: boxes whose bounding circles are apart cannot
// touch. The AABB tree already pruned by AABB; this removes most remaining diagonal cases.
struct Circle {
  double x = 0, y = 0, r = 0;
};
bool circles_apart(const Circle& a, const Circle& b) {
  const double dx = a.x - b.x, dy = a.y - b.y, rr = a.r + b.r;
  return dx * dx + dy * dy > rr * rr;
}
Circle circle_of(const OrientedBox& box) {
  return {box.center_m.x, box.center_m.y, 0.5 * std::hypot(box.length_m, box.width_m)};
}

}  // namespace

struct CollisionChecker::Impl {
  // Static road-edge segments.
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> edge_objects;
  std::vector<Circle> edge_circles;
  fcl::DynamicAABBTreeCollisionManagerd edge_manager;

  // Agents: one object per agent index; only present ones are registered in agent_manager.
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> agent_objects;
  std::vector<std::shared_ptr<fcl::Boxd>> agent_shapes;
  std::vector<Circle> agent_circles;
  std::vector<std::uint8_t> present;
  std::vector<std::uint8_t> registered;  // presence mask the manager was built from
  fcl::DynamicAABBTreeCollisionManagerd agent_manager;

  mutable NarrowPhase narrow;

  const fcl::CollisionObjectd& agent(int i, const char* what) const {
    IMAPSIM_CHECK(i >= 0 && i < static_cast<int>(present.size()), what, ": agent ", i,
                  " out of range [0, ", present.size(), ")");
    IMAPSIM_CHECK(present[i], what, ": agent ", i, " is not present");
    return *agent_objects[i];
  }
};

CollisionChecker::CollisionChecker(const RoadGraph& roads) : impl_(std::make_unique<Impl>()) {
  std::vector<fcl::CollisionObjectd*> raw;
  for (int index : roads.of_type(RoadType::kRoadEdge)) {
    const auto& points = roads.polylines()[index].points_m;
    for (std::size_t k = 0; k + 1 < points.size(); ++k) {
      const Vec2 a = points[k], b = points[k + 1];
      const Vec2 d = b - a;
      const double length = d.norm();
      if (!(length > 1e-9)) continue;  // repeated points carry no edge
      OrientedBox box;
      box.center_m = 0.5 * (a + b);
      box.cos_heading = d.x / length;
      box.sin_heading = d.y / length;
      box.length_m = length;
      box.width_m = kRoadEdgeThicknessM;
      check_box(box, "road-edge segment of polyline", index);
      auto object = std::make_unique<fcl::CollisionObjectd>(
          std::make_shared<fcl::Boxd>(length, kRoadEdgeThicknessM, kZExtentM), box_transform(box));
      object->computeAABB();
      object->setUserData(tag_edge(static_cast<int>(impl_->edge_objects.size())));
      impl_->edge_circles.push_back(circle_of(box));
      raw.push_back(object.get());
      impl_->edge_objects.push_back(std::move(object));
    }
  }
  impl_->edge_manager.registerObjects(raw);
  impl_->edge_manager.setup();
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

int CollisionChecker::num_agents() const { return static_cast<int>(impl_->present.size()); }
int CollisionChecker::num_road_edge_segments() const {
  return static_cast<int>(impl_->edge_objects.size());
}

void CollisionChecker::update(std::span<const OrientedBox> boxes, std::span<const std::uint8_t> present) {
  IMAPSIM_CHECK(boxes.size() == present.size(), "CollisionChecker::update: ", boxes.size(),
                " boxes but ", present.size(), " presence flags");
  Impl& m = *impl_;
  const std::size_t n = boxes.size();
  while (m.agent_objects.size() < n) {
    auto shape = std::make_shared<fcl::Boxd>(1.0, 1.0, kZExtentM);
    auto object = std::make_unique<fcl::CollisionObjectd>(shape);
    object->setUserData(tag_agent(static_cast<int>(m.agent_objects.size())));
    m.agent_shapes.push_back(std::move(shape));
    m.agent_objects.push_back(std::move(object));
  }
  m.agent_circles.resize(n);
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
    m.agent_objects[i]->setTransform(box_transform(box));
    m.agent_objects[i]->computeAABB();  // without it the manager keeps the old AABB
    m.agent_circles[i] = circle_of(box);
  }

  // Re-register only when the set of present agents changes; otherwise refit the tree.
  if (m.registered != m.present) {
    std::vector<fcl::CollisionObjectd*> raw;
    for (std::size_t i = 0; i < n; ++i)
      if (present[i]) raw.push_back(m.agent_objects[i].get());
    m.agent_manager.clear();
    m.agent_manager.registerObjects(raw);
    m.agent_manager.setup();
    m.registered = m.present;
  } else {
    m.agent_manager.update();
  }
}

namespace {

struct PairsData {
  const std::vector<Circle>* agent_circles;
  NarrowPhase* narrow;
  std::vector<std::pair<int, int>>* pairs;
};

bool pairs_callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
  auto& data = *static_cast<PairsData*>(cdata);
  int i = tag_of(o1), j = tag_of(o2);
  if (i == j) return false;
  if (circles_apart((*data.agent_circles)[i], (*data.agent_circles)[j])) return false;
  if (data.narrow->penetrate(*o1, *o2)) data.pairs->emplace_back(std::min(i, j), std::max(i, j));
  return false;  // keep going: we want every pair
}

struct OffroadData {
  const std::vector<Circle>* agent_circles;
  const std::vector<Circle>* edge_circles;
  NarrowPhase* narrow;
  std::span<std::uint8_t> out;
};

bool offroad_callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
  auto& data = *static_cast<OffroadData*>(cdata);
  int a = tag_of(o1), e = tag_of(o2);
  if (a < 0) std::swap(a, e);
  e = -e - 1;
  if (data.out[a]) return false;  // already known to be offroad
  if (circles_apart((*data.agent_circles)[a], (*data.edge_circles)[e])) return false;
  if (data.narrow->penetrate(*o1, *o2)) data.out[a] = 1;
  return false;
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
  PairsData data{&impl_->agent_circles, &impl_->narrow, &pairs};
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
  if (impl_->edge_objects.empty()) return;
  OffroadData data{&impl_->agent_circles, &impl_->edge_circles, &impl_->narrow, out};
  impl_->agent_manager.collide(&impl_->edge_manager, &data, offroad_callback);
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
  const auto& object = m.agent(agent, "CollisionChecker::road_edge_distance");
  if (m.edge_objects.empty()) return kInf;
  NearestData data{&m.narrow, &object, /*signed_distance=*/false, kInf};
  m.edge_manager.distance(const_cast<fcl::CollisionObjectd*>(&object), &data, nearest_callback);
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
