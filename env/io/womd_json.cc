// WOMD JSON (GPUDrive/Nocturne export) -> Scenario, in one pass over the text with JsonReader.
// Semantics are documented in scenario_loader.h.
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

#include "env/core/error.h"
#include "env/io/json_reader.h"
#include "env/io/plausible_bounds.h"
#include "env/io/scenario_loader.h"

namespace imapsim {

namespace {

using io::JsonKind;
using io::JsonReader;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
// Plausibility bounds for numbers at valid steps (env/io/plausible_bounds.h).
using io::kMaxAbsCoordinateM;
using io::kMaxAbsHeadingRad;
using io::kMaxAbsVelocityMps;
using io::kMaxSizeM;

[[noreturn]] void fail_at(const std::string& source, const std::string& path, const std::string& what) {
  IMAPSIM_FAIL(source, ": ", path, ": ", what);
}

std::string show(double v) { return detail::concat(v); }

// Fails on a duplicate key; `seen` is a bit set over a fixed list of known keys.
void mark_seen(JsonReader& r, unsigned& seen, int bit) {
  if (seen & (1u << bit)) r.fail("duplicate key \"" + r.key() + "\"");
  seen |= 1u << bit;
}

Vec2 read_vec2(JsonReader& r) {
  std::optional<double> x, y;
  r.begin_object();
  while (r.next_key()) {
    const std::string& k = r.key();
    if (k == "x") {
      if (x) r.fail("duplicate key \"x\"");
      x = r.read_double();
    } else if (k == "y") {
      if (y) r.fail("duplicate key \"y\"");
      y = r.read_double();
    } else {
      r.skip_value();  // e.g. "z"
    }
  }
  // The object is closed, so path() names the point itself.
  if (!x) r.fail("missing field 'x'");
  if (!y) r.fail("missing field 'y'");
  return {*x, *y};
}

void read_vec2_array(JsonReader& r, std::vector<Vec2>& out, std::size_t size_hint) {
  out.clear();
  out.reserve(size_hint);
  r.begin_array();
  while (r.next_element()) out.push_back(read_vec2(r));
}

void read_double_array(JsonReader& r, std::vector<double>& out, std::size_t size_hint) {
  out.clear();
  out.reserve(size_hint);
  r.begin_array();
  while (r.next_element()) out.push_back(r.read_double());
}

std::string agent_type_names() { return "vehicle, pedestrian, cyclist, other, unset"; }

std::string road_type_names() {
  std::string names;
  for (int i = 0; i < kNumRoadTypes; ++i)
    names += (i ? ", " : "") + std::string(to_string(static_cast<RoadType>(i)));
  return names;
}

// One object as read, before the checks that need the whole object (lengths, valid mask).
struct RawObject {
  Track track;
  std::optional<std::int64_t> id;
  std::optional<Vec2> goal;
  unsigned seen = 0;
};

enum ObjectKey { kPosition, kVelocity, kHeading, kValid, kWidth, kLength, kType, kGoal, kId };

RawObject read_object(JsonReader& r, std::size_t size_hint) {
  RawObject o;
  Track& t = o.track;
  r.begin_object();
  while (r.next_key()) {
    const std::string& k = r.key();
    if (k == "position") {
      mark_seen(r, o.seen, kPosition);
      read_vec2_array(r, t.position_m, size_hint);
    } else if (k == "velocity") {
      mark_seen(r, o.seen, kVelocity);
      read_vec2_array(r, t.velocity_mps, size_hint);
    } else if (k == "heading") {
      mark_seen(r, o.seen, kHeading);
      read_double_array(r, t.heading_rad, size_hint);
    } else if (k == "valid") {
      mark_seen(r, o.seen, kValid);
      t.valid.reserve(size_hint);
      r.begin_array();
      while (r.next_element()) t.valid.push_back(r.read_bool() ? 1 : 0);
    } else if (k == "width") {
      mark_seen(r, o.seen, kWidth);
      t.width_m = r.read_double();
    } else if (k == "length") {
      mark_seen(r, o.seen, kLength);
      t.length_m = r.read_double();
    } else if (k == "type") {
      mark_seen(r, o.seen, kType);
      const std::string name = r.read_string();
      const auto type = parse_agent_type(name);
      if (!type) r.fail("unknown agent type \"" + name + "\" (known: " + agent_type_names() + ")");
      t.type = *type;
    } else if (k == "goalPosition") {
      mark_seen(r, o.seen, kGoal);
      o.goal = read_vec2(r);
    } else if (k == "id") {
      mark_seen(r, o.seen, kId);
      o.id = r.read_int();
    } else {
      r.skip_value();
    }
  }
  return o;
}

bool plausible(Vec2 v, double bound) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::abs(v.x) <= bound && std::abs(v.y) <= bound;
}

// Checks one finished object and turns it into a Track. `num_steps` is the first object's
// length (-1 while checking the first object itself).
Track finish_object(RawObject o, int index, int num_steps, const std::string& source, const LoadOptions& options) {
  const std::string path = detail::concat("objects[", index, "]");
  static constexpr std::pair<ObjectKey, const char*> kRequired[] = {
      {kPosition, "position"}, {kVelocity, "velocity"}, {kHeading, "heading"}, {kValid, "valid"},
      {kWidth, "width"},       {kLength, "length"},     {kType, "type"}};
  for (const auto& [bit, name] : kRequired)
    if (!(o.seen & (1u << bit))) fail_at(source, path, std::string("missing field '") + name + "'");

  Track& t = o.track;
  const std::size_t n = t.valid.size();
  auto check_len = [&](std::size_t len, const char* name) {
    if (len != n)
      fail_at(source, path, detail::concat("length mismatch: ", name, " has ", len, " entries but valid has ", n));
  };
  check_len(t.position_m.size(), "position");
  check_len(t.velocity_mps.size(), "velocity");
  check_len(t.heading_rad.size(), "heading");
  if (num_steps >= 0 && static_cast<int>(n) != num_steps)
    fail_at(source, path, detail::concat("length mismatch: this object has ", n, " steps but objects[0] has ", num_steps));

  bool any_valid = false;
  const double heading_scale = options.headings_in_degrees ? kPi / 180.0 : 1.0;
  for (std::size_t s = 0; s < n; ++s) {
    if (!t.valid[s]) {
      t.position_m[s] = {kNaN, kNaN};
      t.velocity_mps[s] = {kNaN, kNaN};
      t.heading_rad[s] = kNaN;
      continue;
    }
    any_valid = true;
    auto at = [s] { return detail::concat("[", s, "]"); };
    if (!plausible(t.position_m[s], kMaxAbsCoordinateM))
      fail_at(source, path + ".position" + at(),
              detail::concat("(", show(t.position_m[s].x), ", ", show(t.position_m[s].y),
                             ") at a valid step is not finite or beyond ", kMaxAbsCoordinateM, " m"));
    if (!plausible(t.velocity_mps[s], kMaxAbsVelocityMps))
      fail_at(source, path + ".velocity" + at(),
              detail::concat("(", show(t.velocity_mps[s].x), ", ", show(t.velocity_mps[s].y),
                             ") at a valid step is not finite or beyond ", kMaxAbsVelocityMps, " m/s"));
    const double h = t.heading_rad[s] * heading_scale;
    if (!std::isfinite(h) || std::abs(h) > kMaxAbsHeadingRad)
      fail_at(source, path + ".heading" + at(),
              detail::concat(show(t.heading_rad[s]), " at a valid step is not finite or beyond ",
                             kMaxAbsHeadingRad, " rad"));
    t.heading_rad[s] = h;
  }

  auto check_size = [&](double& v, const char* name) {
    if (!any_valid) {
      if (!std::isfinite(v)) v = 0.0;  // never used: the object never exists
      return;
    }
    if (!std::isfinite(v) || v < 0.0 || v > kMaxSizeM)
      fail_at(source, path + "." + name,
              detail::concat(show(v), " is not a plausible size for an object that is valid at some step (0..",
                             kMaxSizeM, " m)"));
  };
  check_size(t.length_m, "length");
  check_size(t.width_m, "width");

  if (any_valid && o.goal) {
    if (!plausible(*o.goal, kMaxAbsCoordinateM))
      fail_at(source, path + ".goalPosition",
              detail::concat("(", show(o.goal->x), ", ", show(o.goal->y), ") is not finite or beyond ",
                             kMaxAbsCoordinateM, " m"));
    t.goal_m = o.goal;
  }
  t.id = o.id ? *o.id : index;
  return std::move(o.track);
}

Polyline read_road(JsonReader& r, int index, const std::string& source) {
  Polyline p;
  unsigned seen = 0;
  r.begin_object();
  while (r.next_key()) {
    const std::string& k = r.key();
    if (k == "geometry") {
      mark_seen(r, seen, 0);
      read_vec2_array(r, p.points_m, 0);
    } else if (k == "type") {
      mark_seen(r, seen, 1);
      const std::string name = r.read_string();
      const auto type = parse_road_type(name);
      if (!type) r.fail("unknown road type \"" + name + "\" (known: " + road_type_names() + ")");
      p.type = *type;
    } else if (k == "id") {
      mark_seen(r, seen, 2);
      p.id = r.read_int();
    } else {
      r.skip_value();
    }
  }
  const std::string path = detail::concat("roads[", index, "]");
  if (!(seen & 1u)) fail_at(source, path, "missing field 'geometry'");
  if (!(seen & 2u)) fail_at(source, path, "missing field 'type'");
  if (!(seen & 4u)) p.id = index;
  for (std::size_t i = 0; i < p.points_m.size(); ++i)
    if (!plausible(p.points_m[i], kMaxAbsCoordinateM))
      fail_at(source, path + detail::concat(".geometry[", i, "]"),
              detail::concat("(", show(p.points_m[i].x), ", ", show(p.points_m[i].y),
                             ") is not finite or beyond ", kMaxAbsCoordinateM, " m"));
  return p;
}

// Accepts "stop" as well as WOMD's enum spelling "LANE_STATE_STOP".
std::optional<SignalState> parse_signal(std::string name) {
  constexpr std::string_view kPrefix = "LANE_STATE_";
  if (name.starts_with(kPrefix)) {
    name.erase(0, kPrefix.size());
    for (char& c : name) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  }
  return parse_signal_state(name);
}

struct RawLight {
  std::string key;
  std::int64_t lane_id = -1;
  std::vector<SignalState> states;
  std::vector<double> x, y;
  std::vector<std::int64_t> time_index;
};

RawLight read_light(JsonReader& r) {
  RawLight l;
  l.key = r.key();
  const auto [end, ec] = std::from_chars(l.key.data(), l.key.data() + l.key.size(), l.lane_id);
  if (ec != std::errc() || end != l.key.data() + l.key.size() || l.key.empty())
    r.fail("traffic-light key \"" + l.key + "\" is not an integer lane id");
  unsigned seen = 0;
  r.begin_object();
  while (r.next_key()) {
    const std::string& k = r.key();
    if (k == "state") {
      mark_seen(r, seen, 0);
      r.begin_array();
      while (r.next_element()) {
        const std::string name = r.read_string();
        const auto state = parse_signal(name);
        if (!state) r.fail("unknown traffic-light state \"" + name + "\"");
        l.states.push_back(*state);
      }
    } else if (k == "x") {
      mark_seen(r, seen, 1);
      read_double_array(r, l.x, 0);
    } else if (k == "y") {
      mark_seen(r, seen, 2);
      read_double_array(r, l.y, 0);
    } else if (k == "time_index") {
      mark_seen(r, seen, 3);
      r.begin_array();
      while (r.next_element()) l.time_index.push_back(r.read_int());
    } else {
      r.skip_value();  // "z"
    }
  }
  static constexpr const char* kNames[] = {"state", "x", "y", "time_index"};
  for (int b = 0; b < 4; ++b)
    if (!(seen & (1u << b))) r.fail(std::string("traffic light \"") + l.key + "\": missing field '" + kNames[b] + "'");
  return l;
}

TrafficLight finish_light(const RawLight& l, int num_steps, int current_step, const std::string& source) {
  const std::string path = "tl_states[\"" + l.key + "\"]";
  const std::size_t n = l.states.size();
  if (l.x.size() != n || l.y.size() != n || l.time_index.size() != n)
    fail_at(source, path, detail::concat("length mismatch: state has ", n, " entries, x ", l.x.size(), ", y ",
                                         l.y.size(), ", time_index ", l.time_index.size()));
  if (n == 0) fail_at(source, path, "no samples");
  TrafficLight light;
  light.lane_id = l.lane_id;
  light.state.assign(static_cast<std::size_t>(num_steps), SignalState::kUnknown);
  std::size_t stop_sample = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t t = l.time_index[k];
    if (t < 0 || t >= num_steps)
      fail_at(source, path + detail::concat(".time_index[", k, "]"),
              detail::concat(t, " is outside the scene's steps [0, ", num_steps, ")"));
    if (!plausible({l.x[k], l.y[k]}, kMaxAbsCoordinateM))
      fail_at(source, path + detail::concat(".x[", k, "]"),
              detail::concat("stop point (", show(l.x[k]), ", ", show(l.y[k]), ") is not finite or beyond ",
                             kMaxAbsCoordinateM, " m"));
    light.state[static_cast<std::size_t>(t)] = l.states[k];
    if (t == current_step) stop_sample = k;
  }
  light.stop_point_m = {l.x[stop_sample], l.y[stop_sample]};
  return light;
}

void read_metadata(JsonReader& r, ScenarioMetadata& m) {
  unsigned seen = 0;
  auto read_index = [&r]() {
    const std::int64_t v = r.read_int();
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
      r.fail(detail::concat(v, " is not a valid index"));
    return static_cast<int>(v);
  };
  r.begin_object();
  while (r.next_key()) {
    const std::string& k = r.key();
    if (k == "sdc_track_index") {
      mark_seen(r, seen, 0);
      m.sdc_track_index = read_index();
    } else if (k == "tracks_to_predict") {
      mark_seen(r, seen, 1);
      r.begin_array();
      while (r.next_element()) {
        // Either {"track_index": i, "difficulty": d} (GPUDrive) or a bare index.
        if (r.peek() == JsonKind::kNumber) {
          m.tracks_to_predict.push_back(read_index());
          continue;
        }
        std::optional<int> index;
        r.begin_object();
        while (r.next_key()) {
          if (r.key() == "track_index") {
            if (index) r.fail("duplicate key \"track_index\"");
            index = read_index();
          } else {
            r.skip_value();
          }
        }
        if (!index) r.fail("missing field 'track_index'");
        m.tracks_to_predict.push_back(*index);
      }
    } else if (k == "objects_of_interest") {
      mark_seen(r, seen, 2);
      r.begin_array();
      while (r.next_element()) m.objects_of_interest.push_back(read_index());
    } else {
      r.skip_value();
    }
  }
}

std::string file_name_of(const std::string& source) {
  const auto slash = source.find_last_of('/');
  return slash == std::string::npos ? source : source.substr(slash + 1);
}

}  // namespace

Scenario parse_womd_json(std::string_view text, const std::string& source, const LoadOptions& options) {
  Scenario s;
  s.source = source;
  s.dt_s = 0.1;
  s.current_step = 10;

  JsonReader r(text, source);
  std::vector<Polyline> roads;
  std::vector<RawLight> lights;
  std::optional<std::string> name;
  unsigned seen = 0;
  enum TopKey { kName, kScenarioId, kObjects, kRoads, kTlStates, kMetadata };

  r.begin_object();
  while (r.next_key()) {
    const std::string& k = r.key();
    if (k == "name") {
      mark_seen(r, seen, kName);
      name = r.read_string();
    } else if (k == "scenario_id") {
      mark_seen(r, seen, kScenarioId);
      s.scenario_id = r.read_string();
    } else if (k == "objects") {
      mark_seen(r, seen, kObjects);
      r.begin_array();
      int num_steps = -1;
      while (r.next_element()) {
        const int index = static_cast<int>(s.tracks.size());
        RawObject o = read_object(r, num_steps < 0 ? 0 : static_cast<std::size_t>(num_steps));
        s.tracks.push_back(finish_object(std::move(o), index, num_steps, source, options));
        if (num_steps < 0) num_steps = static_cast<int>(s.tracks.back().valid.size());
      }
      s.num_steps = num_steps;
    } else if (k == "roads") {
      mark_seen(r, seen, kRoads);
      r.begin_array();
      while (r.next_element()) roads.push_back(read_road(r, static_cast<int>(roads.size()), source));
    } else if (k == "tl_states") {
      mark_seen(r, seen, kTlStates);
      const JsonKind kind = r.peek();
      if (kind == JsonKind::kObject) {
        r.begin_object();
        while (r.next_key()) lights.push_back(read_light(r));
      } else if (kind == JsonKind::kArray) {
        // Some exports write an empty list when a scene has no lights.
        r.begin_array();
        if (r.next_element()) r.fail("expected an object keyed by lane id (a list is accepted only when empty)");
      } else if (kind == JsonKind::kNull) {
        r.skip_value();
      } else {
        r.fail("expected an object keyed by lane id but found " + std::string(io::to_string(kind)));
      }
    } else if (k == "metadata") {
      mark_seen(r, seen, kMetadata);
      read_metadata(r, s.metadata);
    } else {
      r.skip_value();
    }
  }
  r.finish();

  if (!(seen & (1u << kObjects))) fail_at(source, "(root)", "missing field 'objects'");
  if (!(seen & (1u << kRoads))) fail_at(source, "(root)", "missing field 'roads'");
  if (s.tracks.empty()) fail_at(source, "objects", "is empty: a scene needs at least one agent");
  if (s.num_steps < s.current_step + 1)
    fail_at(source, "objects[0]",
            detail::concat("has ", s.num_steps, " steps; a WOMD scene needs at least ", s.current_step + 1,
                           " (history up to the current step ", s.current_step, ")"));
  s.name = name ? *name : file_name_of(source);

  // Ids must be unique: Scenario::find_track and controllers address agents by id.
  std::unordered_map<std::int64_t, int> by_id;
  for (int i = 0; i < static_cast<int>(s.tracks.size()); ++i) {
    const auto [it, fresh] = by_id.emplace(s.tracks[i].id, i);
    if (!fresh)
      fail_at(source, detail::concat("objects[", i, "].id"),
              detail::concat(s.tracks[i].id, " duplicates objects[", it->second, "].id"));
  }
  for (std::size_t k = 0; k < s.metadata.tracks_to_predict.size(); ++k) {
    const int i = s.metadata.tracks_to_predict[k];
    if (i < 0 || i >= static_cast<int>(s.tracks.size()))
      fail_at(source, detail::concat("metadata.tracks_to_predict[", k, "]"),
              detail::concat("track_index ", i, " is outside objects[0..", s.tracks.size(), ")"));
  }

  s.road_graph = RoadGraph(std::move(roads));
  for (const RawLight& l : lights) s.traffic_lights.push_back(finish_light(l, s.num_steps, s.current_step, source));
  choose_ego(s);
  return s;
}

}  // namespace imapsim
