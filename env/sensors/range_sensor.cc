// Box2D 2.4 behind RangeSensor. The only file that sees Box2D types.
//
// Two b2Worlds: the shared RoadEdgeRays world holds a static body with one two-sided
// b2EdgeShape per road-edge segment (chain shapes would make one-sided edges, invisible from
// behind); each sensor's own world holds one kinematic body per agent index with a box fixture.
// A ray is cast in the road world, then in the agent world with the same callback, which keeps
// the closest fixture by clipping the ray (b2World::RayCast is const and keeps its traversal
// stack per call, so sensors share the road world across threads). Bodies are only moved with
// SetTransform, never simulated; world.Step(0, 0, 0) after each update() flushes the
// broad-phase move buffer, which SetTransform fills and only a step empties (kinematic bodies
// never make contacts, so that step does no other work).
#include "env/sensors/range_sensor.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "env/core/error.h"

namespace imapsim {
namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

// Fixture user data: road-edge polyline p -> 2p, agent i -> 2i + 1.
std::uintptr_t tag_edge(int polyline) { return static_cast<std::uintptr_t>(polyline) * 2u; }
std::uintptr_t tag_agent(int agent) { return static_cast<std::uintptr_t>(agent) * 2u + 1u; }

class ClosestHit final : public b2RayCastCallback {
 public:
  explicit ClosestHit(int self_agent) : self_tag_(self_agent >= 0 ? tag_agent(self_agent) : 0), has_self_(self_agent >= 0) {}

  float ReportFixture(b2Fixture* fixture, const b2Vec2&, const b2Vec2&, float fraction) override {
    const std::uintptr_t tag = fixture->GetUserData().pointer;
    if (has_self_ && tag == self_tag_) return -1.0f;  // filter: continue as if not there
    // Farther than the closest hit of an earlier world's cast: keep that one, clip to it.
    if (hit_ && fraction > fraction_) return fraction_;
    fraction_ = fraction;
    tag_ = tag;
    hit_ = true;
    return fraction;  // clip: only nearer fixtures are reported from now on
  }

  bool hit() const { return hit_; }
  float fraction() const { return fraction_; }
  RayHit what() const {
    if (!hit_) return {};
    return {(tag_ & 1u) ? RayHit::Kind::kAgent : RayHit::Kind::kRoadEdge, static_cast<int>(tag_ >> 1)};
  }

 private:
  std::uintptr_t self_tag_;
  bool has_self_;
  bool hit_ = false;
  float fraction_ = 1.0f;
  std::uintptr_t tag_ = 0;
};

}  // namespace

struct RoadEdgeRays::Impl {
  b2World world{b2Vec2(0.0f, 0.0f)};
};

RoadEdgeRays::RoadEdgeRays(const RoadGraph& roads) : impl_(std::make_unique<Impl>()) {
  b2BodyDef def;
  def.type = b2_staticBody;
  b2Body* edges = impl_->world.CreateBody(&def);
  for (int index : roads.of_type(RoadType::kRoadEdge)) {
    const auto& points = roads.polylines()[index].points_m;
    for (std::size_t k = 0; k + 1 < points.size(); ++k) {
      const Vec2 a = points[k], b = points[k + 1];
      if (!((b - a).norm() > 1e-6)) continue;  // repeated points carry no edge
      b2EdgeShape shape;
      shape.SetTwoSided(b2Vec2(static_cast<float>(a.x), static_cast<float>(a.y)),
                        b2Vec2(static_cast<float>(b.x), static_cast<float>(b.y)));
      b2FixtureDef fixture;
      fixture.shape = &shape;
      fixture.userData.pointer = tag_edge(index);
      edges->CreateFixture(&fixture);
    }
  }
}

RoadEdgeRays::~RoadEdgeRays() = default;

struct RangeSensor::Impl {
  std::shared_ptr<const RoadEdgeRays> roads;  // null when road edges are not seen
  b2World world{b2Vec2(0.0f, 0.0f)};          // the agents
  std::vector<b2Body*> agent_bodies;
  std::vector<b2Fixture*> agent_fixtures;  // nullptr while the agent has no box
  std::vector<b2Vec2> agent_half_extents;
  std::vector<double> angles_rad;
};

RangeSensor::RangeSensor(std::shared_ptr<const RoadEdgeRays> roads, const RangeSensorConfig& config)
    : config_(config), impl_(std::make_unique<Impl>()) {
  if (config.num_rays < 1) IMAPSIM_FAIL("range sensor: num_rays must be >= 1, got ", config.num_rays);
  if (!(config.fov_rad > 0.0) || !std::isfinite(config.fov_rad))
    IMAPSIM_FAIL("range sensor: fov_rad must be positive and finite, got ", config.fov_rad);
  if (!(config.max_range_m > 0.0) || !std::isfinite(config.max_range_m))
    IMAPSIM_FAIL("range sensor: max_range_m must be positive and finite, got ", config.max_range_m);
  if (roads == nullptr && config.see_road_edges)
    IMAPSIM_FAIL("range sensor: see_road_edges is on but no road edges were given");

  const int n = config.num_rays;
  impl_->angles_rad.resize(n);
  const bool full_circle = config.fov_rad >= kTwoPi;
  for (int k = 0; k < n; ++k) {
    if (full_circle)
      impl_->angles_rad[k] = k * kTwoPi / n;
    else
      impl_->angles_rad[k] = n == 1 ? 0.0 : -0.5 * config.fov_rad + k * config.fov_rad / (n - 1);
  }
  if (config.see_road_edges) impl_->roads = std::move(roads);
}

RangeSensor::RangeSensor(const RoadGraph& roads, const RangeSensorConfig& config)
    : RangeSensor(config.see_road_edges ? std::make_shared<const RoadEdgeRays>(roads) : nullptr, config) {}

RangeSensor::~RangeSensor() = default;
RangeSensor::RangeSensor(RangeSensor&&) noexcept = default;
RangeSensor& RangeSensor::operator=(RangeSensor&&) noexcept = default;

std::span<const double> RangeSensor::ray_angles_rad() const { return impl_->angles_rad; }

void RangeSensor::update(std::span<const OrientedBox> boxes, std::span<const std::uint8_t> present) {
  IMAPSIM_CHECK(boxes.size() == present.size(), "RangeSensor::update: ", boxes.size(), " boxes but ",
                present.size(), " presence flags");
  if (!config_.see_agents) return;
  Impl& m = *impl_;
  while (m.agent_bodies.size() < boxes.size()) {
    b2BodyDef def;
    def.type = b2_kinematicBody;
    def.enabled = false;
    m.agent_bodies.push_back(m.world.CreateBody(&def));
    m.agent_fixtures.push_back(nullptr);
    m.agent_half_extents.emplace_back(0.0f, 0.0f);
  }
  for (std::size_t i = boxes.size(); i < m.agent_bodies.size(); ++i) m.agent_bodies[i]->SetEnabled(false);

  for (std::size_t i = 0; i < boxes.size(); ++i) {
    b2Body* body = m.agent_bodies[i];
    const OrientedBox& box = boxes[i];
    const bool visible = present[i] && box.length_m > 0.0 && box.width_m > 0.0;
    if (!visible) {
      body->SetEnabled(false);  // removes its proxies from the broad phase
      continue;
    }
    IMAPSIM_CHECK(std::isfinite(box.center_m.x) && std::isfinite(box.center_m.y) &&
                      std::isfinite(box.length_m) && std::isfinite(box.width_m) &&
                      std::isfinite(box.cos_heading) && std::isfinite(box.sin_heading),
                  "RangeSensor::update: agent ", i, " has a non-finite box");
    const b2Vec2 half(static_cast<float>(0.5 * box.length_m), static_cast<float>(0.5 * box.width_m));
    if (m.agent_fixtures[i] == nullptr || half.x != m.agent_half_extents[i].x ||
        half.y != m.agent_half_extents[i].y) {
      if (m.agent_fixtures[i] != nullptr) body->DestroyFixture(m.agent_fixtures[i]);
      b2PolygonShape shape;
      shape.SetAsBox(half.x, half.y);
      b2FixtureDef fixture;
      fixture.shape = &shape;
      fixture.userData.pointer = tag_agent(static_cast<int>(i));
      m.agent_fixtures[i] = body->CreateFixture(&fixture);
      m.agent_half_extents[i] = half;
    }
    body->SetEnabled(true);
    body->SetTransform(b2Vec2(static_cast<float>(box.center_m.x), static_cast<float>(box.center_m.y)),
                       static_cast<float>(std::atan2(box.sin_heading, box.cos_heading)));
  }
  m.world.Step(0.0f, 0, 0);
}

void RangeSensor::scan(Vec2 origin_m, double heading_rad, int self_agent, std::span<double> ranges_m,
                       std::span<RayHit> hits) const {
  const int n = config_.num_rays;
  IMAPSIM_CHECK(static_cast<int>(ranges_m.size()) == n, "RangeSensor::scan: ranges has ", ranges_m.size(),
                " slots for ", n, " rays");
  IMAPSIM_CHECK(hits.empty() || static_cast<int>(hits.size()) == n, "RangeSensor::scan: hits has ",
                hits.size(), " slots for ", n, " rays");
  IMAPSIM_CHECK(std::isfinite(origin_m.x) && std::isfinite(origin_m.y) && std::isfinite(heading_rad),
                "RangeSensor::scan: non-finite pose (", origin_m.x, ", ", origin_m.y, ", ", heading_rad, ")");
  const b2Vec2 from(static_cast<float>(origin_m.x), static_cast<float>(origin_m.y));
  for (int k = 0; k < n; ++k) {
    const double angle = heading_rad + impl_->angles_rad[k];
    const b2Vec2 to(static_cast<float>(origin_m.x + config_.max_range_m * std::cos(angle)),
                    static_cast<float>(origin_m.y + config_.max_range_m * std::sin(angle)));
    ClosestHit callback(self_agent);
    if (impl_->roads) impl_->roads->impl_->world.RayCast(&callback, from, to);
    impl_->world.RayCast(&callback, from, to);
    ranges_m[k] = callback.hit() ? static_cast<double>(callback.fraction()) * config_.max_range_m
                                 : config_.max_range_m;
    if (!hits.empty()) hits[k] = callback.what();
  }
}

}  // namespace imapsim
