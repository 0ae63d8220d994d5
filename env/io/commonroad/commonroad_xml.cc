// CommonRoad XML -> Scenario: the document checks, the obstacle tracks and the ego. Semantics
// are documented in commonroad_xml.h; the XML itself is read by commonroad_reader.cc and the
// lanelets converted by commonroad_map.cc.
#include "env/io/commonroad/commonroad_xml.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <unordered_map>

#include "env/core/error.h"
#include "env/io/commonroad/commonroad_map.h"
#include "env/io/commonroad/commonroad_reader.h"
#include "env/io/plausible_bounds.h"

namespace imapsim {

namespace {

using commonroad::RawDocument;
using commonroad::RawObstacle;
using commonroad::RawState;
using commonroad::ShapeKind;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using io::kMaxAbsCoordinateM;
using io::kMaxAbsHeadingRad;
using io::kMaxAbsVelocityMps;
using io::kMaxSizeM;

struct TypeEntry {
  std::string_view name;
  AgentType type;
};
// CommonRoad 2020a's ObstacleType values.
constexpr TypeEntry kTypes[] = {
    {"car", AgentType::kVehicle}, {"truck", AgentType::kVehicle}, {"bus", AgentType::kVehicle},
    {"taxi", AgentType::kVehicle}, {"priorityVehicle", AgentType::kVehicle},
    {"parkedVehicle", AgentType::kVehicle}, {"bicycle", AgentType::kCyclist},
    {"motorcycle", AgentType::kCyclist}, {"pedestrian", AgentType::kPedestrian},
    {"unknown", AgentType::kOther}, {"train", AgentType::kOther},
    {"constructionZone", AgentType::kOther}, {"roadBoundary", AgentType::kOther},
    {"building", AgentType::kOther}, {"pillar", AgentType::kOther}, {"median", AgentType::kOther},
};

std::string known_types() {
  std::string out;
  for (const auto& t : kTypes) out += (out.empty() ? "" : ", ") + std::string(t.name);
  return out;
}

std::string where(const RawObstacle& o, const std::string& source) {
  return detail::concat(source, ": ", o.is_static ? "staticObstacle " : "dynamicObstacle ", o.id, " (line ", o.line, "): ");
}

double checked_size(const std::optional<double>& v, const char* what, const RawObstacle& o, const std::string& source) {
  if (!v) IMAPSIM_FAIL(where(o, source), "shape without <", what, ">");
  if (!(*v > 0 && *v <= kMaxSizeM)) IMAPSIM_FAIL(where(o, source), "<", what, "> ", *v, " is outside (0, 100] m");
  return *v;
}

// One state's checked values; `dynamic` states also need a velocity.
struct State {
  std::int64_t time = 0;
  Vec2 position_m;
  double heading_rad = 0;
  double speed_mps = 0;
};

State checked_state(const RawState& r, const char* element, const RawObstacle& o, const std::string& source, bool dynamic) {
  auto fail = [&](const auto&... what) {
    IMAPSIM_FAIL(where(o, source), element, " (line ", r.line, "): ", what...);
  };
  if (!r.time) fail("missing <time>");
  if (!r.position_m) fail("missing <position>");
  if (!r.orientation_rad) fail("missing <orientation>");
  if (dynamic && !r.velocity_mps) fail("missing <velocity>");
  if (*r.time < 0 || *r.time > kCommonRoadMaxStep) fail("time step ", *r.time, " is outside [0, ", kCommonRoadMaxStep, "]");
  const Vec2 p = *r.position_m;
  if (std::abs(p.x) > kMaxAbsCoordinateM || std::abs(p.y) > kMaxAbsCoordinateM)
    fail("position (", p.x, ", ", p.y, ") is beyond 1e6 m");
  if (std::abs(*r.orientation_rad) > kMaxAbsHeadingRad) fail("orientation ", *r.orientation_rad, " is beyond 1e4 rad");
  const double v = r.velocity_mps.value_or(0.0);
  if (std::abs(v) > kMaxAbsVelocityMps) fail("velocity ", v, " m/s is beyond 1e3 m/s");
  return {*r.time, p, *r.orientation_rad, v};
}

Track new_track(const RawObstacle& o, const std::string& source) {
  Track t;
  t.id = o.id;
  if (!o.type) IMAPSIM_FAIL(where(o, source), "missing <type>");
  const auto type = commonroad_agent_type(*o.type);
  if (!type) IMAPSIM_FAIL(where(o, source), "unknown obstacle type \"", *o.type, "\" (known: ", known_types(), ")");
  t.type = *type;
  switch (o.shape) {
    case ShapeKind::kNone: IMAPSIM_FAIL(where(o, source), "missing <shape>");
    case ShapeKind::kRectangle:
      t.length_m = checked_size(o.length_m, "length", o, source);
      t.width_m = checked_size(o.width_m, "width", o, source);
      break;
    case ShapeKind::kCircle: t.length_m = t.width_m = 2 * checked_size(o.radius_m, "radius", o, source); break;
  }
  if (!o.initial) IMAPSIM_FAIL(where(o, source), "missing <initialState>");
  return t;
}

void resize_track(Track& t, int num_steps) {
  t.position_m.assign(num_steps, {kNaN, kNaN});
  t.velocity_mps.assign(num_steps, {kNaN, kNaN});
  t.heading_rad.assign(num_steps, kNaN);
  t.valid.assign(num_steps, 0);
}

void put(Track& t, const State& s) {
  const auto k = static_cast<std::size_t>(s.time);
  t.position_m[k] = s.position_m;
  t.heading_rad[k] = s.heading_rad;
  t.velocity_mps[k] = {s.speed_mps * std::cos(s.heading_rad), s.speed_mps * std::sin(s.heading_rad)};
  t.valid[k] = 1;
}

// A dynamic obstacle's states in step order: the initial state, then one per following step.
std::vector<State> dynamic_states(const RawObstacle& o, const std::string& source) {
  if (!o.has_trajectory) IMAPSIM_FAIL(where(o, source), "missing <trajectory>");
  if (o.trajectory.empty()) IMAPSIM_FAIL(where(o, source), "<trajectory> holds no <state>");
  std::vector<State> states;
  states.reserve(o.trajectory.size() + 1);
  states.push_back(checked_state(*o.initial, "initialState", o, source, true));
  for (const RawState& r : o.trajectory) {
    const State s = checked_state(r, "trajectory state", o, source, true);
    if (s.time != states.back().time + 1)
      IMAPSIM_FAIL(where(o, source), "trajectory state (line ", r.line, "): time steps out of order: ", s.time,
                   " follows ", states.back().time, " (one state per step, increasing by 1)");
    states.push_back(s);
  }
  return states;
}

std::string scene_name(const RawDocument& doc, const std::string& source) {
  if (doc.benchmark_id && !doc.benchmark_id->empty()) return *doc.benchmark_id;
  return std::filesystem::path(source).filename().string();
}

void check_document(const RawDocument& doc, const std::string& source) {
  if (!doc.version) IMAPSIM_FAIL(source, ": <commonRoad> without a commonRoadVersion attribute");
  if (*doc.version != "2020a")
    IMAPSIM_FAIL(source, ": <commonRoad> commonRoadVersion=\"", *doc.version, "\" is not supported (this reader implements 2020a)");
  if (!doc.time_step_s) IMAPSIM_FAIL(source, ": <commonRoad> without a timeStepSize attribute");
  if (std::abs(*doc.time_step_s - kCommonRoadDtS) > 1e-9)
    IMAPSIM_FAIL(source, ": <commonRoad> timeStepSize=\"", *doc.time_step_s, "\" is not supported: the simulator steps at ",
                 kCommonRoadDtS, " s and this reader does not resample");
}

}  // namespace

std::optional<AgentType> commonroad_agent_type(std::string_view type) {
  for (const auto& t : kTypes)
    if (t.name == type) return t.type;
  return std::nullopt;
}

bool looks_like_commonroad_xml(std::string_view text) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  for (;;) {
    const auto start = text.find_first_not_of(" \t\r\n");
    if (start == std::string_view::npos) return false;
    text.remove_prefix(start);
    std::string_view close;
    if (text.starts_with("<?")) close = "?>";
    else if (text.starts_with("<!--")) close = "-->";
    else if (text.starts_with("<!DOCTYPE")) close = text.find('[') < text.find('>') ? "]>" : ">";
    else break;
    const auto end = text.find(close);
    if (end == std::string_view::npos) return false;
    text.remove_prefix(end + close.size());
  }
  constexpr std::string_view kRoot = "<commonRoad";
  if (!text.starts_with(kRoot) || text.size() == kRoot.size()) return false;
  const char next = text[kRoot.size()];
  return next == ' ' || next == '\t' || next == '\r' || next == '\n' || next == '>' || next == '/';
}

Scenario parse_commonroad_xml(std::string_view text, const std::string& source) {
  const RawDocument doc = commonroad::read_commonroad_document(text, source);
  check_document(doc, source);
  Scenario s;
  s.source = source;
  s.name = scene_name(doc, source);
  s.scenario_id = doc.benchmark_id.value_or("");
  s.dt_s = kCommonRoadDtS;
  s.road_graph = RoadGraph(commonroad::lanelets_to_polylines(doc.lanelets, source));

  std::unordered_map<std::int64_t, int> line_of_id;
  for (const RawObstacle& o : doc.obstacles)
    if (!line_of_id.emplace(o.id, o.line).second)
      IMAPSIM_FAIL(where(o, source), "duplicate obstacle id (also at line ", line_of_id[o.id], ")");

  // Dynamic obstacles first: their last step sets the scene's length.
  std::vector<std::pair<Track, std::vector<State>>> dynamic;
  std::int64_t last_step = -1;
  for (const RawObstacle& o : doc.obstacles) {
    if (o.is_static) continue;
    Track t = new_track(o, source);
    std::vector<State> states = dynamic_states(o, source);
    last_step = std::max(last_step, states.back().time);
    dynamic.emplace_back(std::move(t), std::move(states));
  }
  if (dynamic.empty()) IMAPSIM_FAIL(source, ": no <dynamicObstacle>: a scene needs recorded traffic");
  s.num_steps = static_cast<int>(last_step + 1);
  s.current_step = std::min(kCommonRoadCurrentStep, s.num_steps - 1);
  s.tracks.reserve(doc.obstacles.size());
  for (auto& [track, states] : dynamic) {
    resize_track(track, s.num_steps);
    for (const State& st : states) put(track, st);
    track.goal_m = states.back().position_m;
    s.tracks.push_back(std::move(track));
  }
  // The ego among the recorded vehicles only; parked objects follow and keep those indices.
  choose_ego(s);
  for (const RawObstacle& o : doc.obstacles) {
    if (!o.is_static) continue;
    Track t = new_track(o, source);
    const State st = checked_state(*o.initial, "initialState", o, source, false);
    resize_track(t, s.num_steps);
    for (int k = 0; k < s.num_steps; ++k) put(t, {k, st.position_m, st.heading_rad, 0.0});
    t.goal_m = st.position_m;
    s.tracks.push_back(std::move(t));
  }
  return s;
}

}  // namespace imapsim
