// The only file that sees the protobuf types (generated from proto/*.proto at build time).
#include "env/io/womd_tfrecord/womd_tfrecord.h"

#include <google/protobuf/arena.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/wire_format_lite.h>

#include <charconv>
#include <climits>
#include <cmath>
#include <filesystem>
#include <map>

#include "env/core/error.h"
#include "env/io/womd_tfrecord/crc32c.h"
#include "womd_scenario.pb.h"

namespace imapsim {

namespace {

namespace pb = imapsim::womd_proto;
using google::protobuf::internal::WireFormatLite;

constexpr int kWomdDefaultCurrentStep = 10;  // WOMD's convention when current_time_index is unset
constexpr int kScenarioIdField = 5;

bool finite(double v) { return std::isfinite(v); }

AgentType agent_type(int value, const std::string& source, int track) {
  switch (value) {
    case 0: return AgentType::kOther;  // TYPE_UNSET, as the JSON loader reads "unset"
    case 1: return AgentType::kVehicle;
    case 2: return AgentType::kPedestrian;
    case 3: return AgentType::kCyclist;
    case 4: return AgentType::kOther;
    default:
      IMAPSIM_FAIL(source, ": tracks[", track, "].object_type ", value,
                   " is not a WOMD object type (0..4)");
  }
}

Vec2 point(const pb::MapPoint& p) { return {p.x(), p.y()}; }

template <typename Points>
std::vector<Vec2> points(const Points& pts, const std::string& source, int feature) {
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(pts.size()));
  for (const auto& p : pts) {
    if (!finite(p.x()) || !finite(p.y()))
      IMAPSIM_FAIL(source, ": map_features[", feature, "] has a non-finite point (", p.x(), ", ",
                   p.y(), ")");
    out.push_back(point(p));
  }
  return out;
}

// The state whose box size stands for the whole track (Track has one size): the current step's
// when valid there, else the first valid one. WOMD sizes vary little per step; the TFRecords
// converted from the JSON export hold one size per track.
const pb::ObjectState* size_state(const pb::Track& track, int current_step) {
  if (current_step < track.states_size() && track.states(current_step).valid())
    return &track.states(current_step);
  for (const auto& s : track.states())
    if (s.valid()) return &s;
  return nullptr;
}

Track convert_track(const pb::Track& in, int index, int num_steps, int current_step,
                    const std::string& source) {
  if (in.states_size() != num_steps)
    IMAPSIM_FAIL(source, ": tracks[", index, "] (id ", in.id(), ") has ", in.states_size(),
                 " states but tracks[0] has ", num_steps, "; WOMD tracks all span the scenario");
  Track t;
  t.id = in.has_id() ? in.id() : index;
  t.type = agent_type(in.object_type(), source, index);
  t.position_m.resize(num_steps);
  t.velocity_mps.resize(num_steps);
  t.heading_rad.resize(num_steps);
  t.valid.resize(num_steps);
  std::optional<Vec2> last_valid;
  for (int k = 0; k < num_steps; ++k) {
    const pb::ObjectState& s = in.states(k);
    t.position_m[k] = {s.center_x(), s.center_y()};
    t.velocity_mps[k] = {s.velocity_x(), s.velocity_y()};
    t.heading_rad[k] = s.heading();
    t.valid[k] = s.valid() ? 1 : 0;
    if (!s.valid()) continue;
    if (!finite(s.center_x()) || !finite(s.center_y()) || !finite(s.heading()) ||
        !finite(s.velocity_x()) || !finite(s.velocity_y()))
      IMAPSIM_FAIL(source, ": tracks[", index, "] (id ", t.id, ") state ", k,
                   " is valid but holds a non-finite value (x ", s.center_x(), ", y ",
                   s.center_y(), ", heading ", s.heading(), ", vx ", s.velocity_x(), ", vy ",
                   s.velocity_y(), ")");
    last_valid = t.position_m[k];
  }
  if (const pb::ObjectState* s = size_state(in, current_step)) {
    if (!finite(s->length()) || !finite(s->width()) || s->length() < 0 || s->width() < 0)
      IMAPSIM_FAIL(source, ": tracks[", index, "] (id ", t.id, ") has an invalid box size (length ",
                   s->length(), ", width ", s->width(), ")");
    t.length_m = s->length();
    t.width_m = s->width();
  }
  // The JSON export's goalPosition is the last valid position; WOMD protos carry no goal.
  t.goal_m = last_valid;
  return t;
}

RoadGraph convert_map(const pb::Scenario& in, const std::string& source) {
  std::vector<Polyline> lines;
  lines.reserve(static_cast<std::size_t>(in.map_features_size()));
  for (int i = 0; i < in.map_features_size(); ++i) {
    const pb::MapFeature& f = in.map_features(i);
    Polyline p;
    p.id = f.has_id() ? f.id() : i;
    switch (f.feature_data_case()) {
      case pb::MapFeature::kLane:
        p.type = RoadType::kLane, p.points_m = points(f.lane().polyline(), source, i);
        break;
      case pb::MapFeature::kRoadLine:
        p.type = RoadType::kRoadLine, p.points_m = points(f.road_line().polyline(), source, i);
        break;
      case pb::MapFeature::kRoadEdge:
        p.type = RoadType::kRoadEdge, p.points_m = points(f.road_edge().polyline(), source, i);
        break;
      case pb::MapFeature::kCrosswalk:
        p.type = RoadType::kCrosswalk, p.points_m = points(f.crosswalk().polygon(), source, i);
        break;
      case pb::MapFeature::kSpeedBump:
        p.type = RoadType::kSpeedBump, p.points_m = points(f.speed_bump().polygon(), source, i);
        break;
      case pb::MapFeature::kDriveway:
        p.type = RoadType::kDriveway, p.points_m = points(f.driveway().polygon(), source, i);
        break;
      case pb::MapFeature::kStopSign:
        p.type = RoadType::kStopSign;
        if (f.stop_sign().has_position())
          p.points_m = points(std::vector<pb::MapPoint>{f.stop_sign().position()}, source, i);
        break;
      case pb::MapFeature::FEATURE_DATA_NOT_SET:
        // A feature kind newer than our schema (its field is unknown to us) or none at all:
        // nothing we could draw or collide with, so it is left out rather than guessed.
        continue;
    }
    lines.push_back(std::move(p));
  }
  return RoadGraph(std::move(lines));
}

std::vector<TrafficLight> convert_lights(const pb::Scenario& in, int num_steps,
                                         const std::string& source) {
  if (in.dynamic_map_states_size() > num_steps)
    IMAPSIM_FAIL(source, ": ", in.dynamic_map_states_size(), " dynamic_map_states for ",
                 num_steps, " time steps");
  std::vector<TrafficLight> lights;
  std::map<std::int64_t, std::size_t> by_lane;  // lane id -> index in lights (first-seen order)
  for (int t = 0; t < in.dynamic_map_states_size(); ++t) {
    for (const auto& ls : in.dynamic_map_states(t).lane_states()) {
      if (ls.state() < 0 || ls.state() >= kNumSignalStates)
        IMAPSIM_FAIL(source, ": dynamic_map_states[", t, "] lane ", ls.lane(), " has state ",
                     ls.state(), ", not a WOMD signal state (0..8)");
      auto [it, inserted] = by_lane.try_emplace(ls.lane(), lights.size());
      if (inserted) {
        TrafficLight light;
        light.lane_id = ls.lane();
        light.stop_point_m = point(ls.stop_point());
        light.state.assign(static_cast<std::size_t>(num_steps), SignalState::kUnknown);
        lights.push_back(std::move(light));
      }
      lights[it->second].state[t] = static_cast<SignalState>(ls.state());
    }
  }
  return lights;
}

Scenario convert(const pb::Scenario& in, const std::string& source) {
  Scenario s;
  s.source = source;
  s.scenario_id = in.scenario_id();
  if (in.tracks_size() == 0) IMAPSIM_FAIL(source, ": scenario has no tracks");
  s.num_steps = in.tracks(0).states_size();
  if (s.num_steps == 0) IMAPSIM_FAIL(source, ": tracks[0] has no states");
  if (in.timestamps_seconds_size() != 0 && in.timestamps_seconds_size() != s.num_steps)
    IMAPSIM_FAIL(source, ": ", in.timestamps_seconds_size(), " timestamps_seconds for ",
                 s.num_steps, " states per track");
  if (in.timestamps_seconds_size() >= 2) {
    const double span = in.timestamps_seconds(s.num_steps - 1) - in.timestamps_seconds(0);
    const double dt = span / (s.num_steps - 1);
    if (!finite(dt) || dt <= 0)
      IMAPSIM_FAIL(source, ": timestamps_seconds are not increasing (first ",
                   in.timestamps_seconds(0), ", last ", in.timestamps_seconds(s.num_steps - 1), ")");
    s.dt_s = dt;
  }
  s.current_step = in.has_current_time_index() ? in.current_time_index() : kWomdDefaultCurrentStep;
  if (s.current_step < 0 || s.current_step >= s.num_steps)
    IMAPSIM_FAIL(source, ": current_time_index ", s.current_step, " is outside the ", s.num_steps,
                 " time steps");

  s.tracks.reserve(static_cast<std::size_t>(in.tracks_size()));
  for (int i = 0; i < in.tracks_size(); ++i)
    s.tracks.push_back(convert_track(in.tracks(i), i, s.num_steps, s.current_step, source));
  s.road_graph = convert_map(in, source);
  s.traffic_lights = convert_lights(in, s.num_steps, source);

  if (in.has_sdc_track_index()) s.metadata.sdc_track_index = in.sdc_track_index();
  for (const auto& p : in.tracks_to_predict()) {
    if (p.track_index() < 0 || p.track_index() >= in.tracks_size())
      IMAPSIM_FAIL(source, ": tracks_to_predict track_index ", p.track_index(),
                   " is outside tracks[0..", in.tracks_size(), ")");
    s.metadata.tracks_to_predict.push_back(p.track_index());
  }
  for (int id : in.objects_of_interest()) s.metadata.objects_of_interest.push_back(id);
  choose_ego(s);  // sdc_track_index when set, else the JSON loader's documented rule
  return s;
}

std::string record_name(const std::string& path, std::int64_t index) {
  return std::filesystem::path(path).filename().string() + ":" + std::to_string(index);
}

// Parses and converts the record `reader` returned last. Under skip_corrupt a bad record is
// reported through the reader and nullopt returned.
std::optional<Scenario> convert_record(TfRecordReader& reader, const std::string& bytes) {
  const std::string source = reader.where();
  if (bytes.size() > static_cast<std::size_t>(INT_MAX)) {
    reader.reject_last("record too large for protobuf");
    return std::nullopt;
  }
  google::protobuf::Arena arena;
  auto* msg = google::protobuf::Arena::CreateMessage<pb::Scenario>(&arena);
  if (!msg->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    reader.reject_last("not a parsable waymo.open_dataset.Scenario protobuf");
    return std::nullopt;
  }
  try {
    Scenario s = convert(*msg, source);
    s.name = record_name(reader.name(), reader.index());
    return s;
  } catch (const Error& e) {
    reader.reject_last(e.what());  // the message already names the record
    return std::nullopt;
  }
}

}  // namespace

TfRecordSpec parse_tfrecord_spec(std::string_view spec_view) {
  const std::string spec(spec_view);
  std::error_code ec;
  if (std::filesystem::exists(spec, ec)) return TfRecordSpec{spec, std::nullopt, std::nullopt};
  const auto slash = spec.find_last_of('/');
  const auto mark = spec.find_last_of(":@");
  if (mark == std::string::npos || mark == 0 || (slash != std::string::npos && mark < slash))
    return TfRecordSpec{spec, std::nullopt, std::nullopt};
  TfRecordSpec out{spec.substr(0, mark), std::nullopt, std::nullopt};
  const std::string sel = spec.substr(mark + 1);
  if (sel.empty()) IMAPSIM_FAIL(spec, ": empty record selector after '", spec[mark], "'");
  if (spec[mark] == '@') {
    out.scenario_id = sel;
    return out;
  }
  std::int64_t index = -1;
  const auto [end, err] = std::from_chars(sel.data(), sel.data() + sel.size(), index);
  if (err != std::errc() || end != sel.data() + sel.size() || index < 0)
    IMAPSIM_FAIL(spec, ": record index '", sel,
                 "' is not a non-negative integer (use FILE@ID for a scenario id)");
  out.index = index;
  return out;
}

bool probe_womd_tfrecord(const std::filesystem::path&, std::string_view first_bytes) {
  if (first_bytes.size() < 12) return false;
  std::uint32_t stored = 0;
  for (int i = 3; i >= 0; --i)
    stored = (stored << 8) | static_cast<unsigned char>(first_bytes[8 + i]);
  return stored == mask_crc32c(crc32c(first_bytes.data(), 8));
}

Scenario womd_scenario_from_proto(std::string_view bytes, const std::string& source) {
  if (bytes.size() > static_cast<std::size_t>(INT_MAX))
    IMAPSIM_FAIL(source, ": record too large for protobuf (", bytes.size(), " bytes)");
  google::protobuf::Arena arena;
  auto* msg = google::protobuf::Arena::CreateMessage<pb::Scenario>(&arena);
  if (!msg->ParseFromArray(bytes.data(), static_cast<int>(bytes.size())))
    IMAPSIM_FAIL(source, ": not a parsable waymo.open_dataset.Scenario protobuf (", bytes.size(),
                 " bytes)");
  return convert(*msg, source);
}

std::optional<std::string> womd_scenario_id(std::string_view bytes) {
  if (bytes.size() > static_cast<std::size_t>(INT_MAX)) return std::nullopt;
  google::protobuf::io::CodedInputStream in(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                            static_cast<int>(bytes.size()));
  std::optional<std::string> id;
  // proto2 semantics: the last occurrence of an optional field wins.
  while (const std::uint32_t tag = in.ReadTag()) {
    if (WireFormatLite::GetTagFieldNumber(tag) == kScenarioIdField &&
        WireFormatLite::GetTagWireType(tag) == WireFormatLite::WIRETYPE_LENGTH_DELIMITED) {
      std::string s;
      if (!WireFormatLite::ReadString(&in, &s)) return std::nullopt;
      id = std::move(s);
    } else if (!WireFormatLite::SkipField(&in, tag)) {
      return std::nullopt;
    }
  }
  if (!in.ConsumedEntireMessage() || in.CurrentPosition() != static_cast<int>(bytes.size()))
    return std::nullopt;
  return id;
}

std::vector<Scenario> load_womd_tfrecord(std::string_view spec_text,
                                         const WomdTfRecordOptions& options,
                                         std::vector<TfRecordProblem>* skipped) {
  const auto spec = parse_tfrecord_spec(spec_text);
  TfRecordReader reader(spec.path, {options.max_record_bytes, options.skip_corrupt});
  std::vector<Scenario> out;
  std::string bytes;
  auto finish = [&] {
    if (skipped) *skipped = reader.skipped();
  };
  if (spec.index) {
    // Earlier records are framed (length CRCs checked) but their data is not read.
    while (reader.index() + 1 < *spec.index)
      if (!reader.skip())
        IMAPSIM_FAIL(spec.path, ": record index ", *spec.index, " is past the end of the file (",
                     reader.index() + 1, " records)");
    const bool got = reader.next(bytes);
    const bool target_skipped = !reader.skipped().empty() &&
                                reader.skipped().back().index == *spec.index;
    if (!target_skipped && (!got || reader.index() != *spec.index))
      IMAPSIM_FAIL(spec.path, ": record index ", *spec.index, " is past the end of the file (",
                   reader.index() + 1, " records)");
    if (!target_skipped)
      if (auto s = convert_record(reader, bytes)) out.push_back(std::move(*s));
    finish();
    return out;
  }
  while (reader.next(bytes)) {
    if (spec.scenario_id && womd_scenario_id(bytes) != spec.scenario_id) continue;
    if (auto s = convert_record(reader, bytes)) out.push_back(std::move(*s));
    if (spec.scenario_id) break;
  }
  finish();
  if (spec.scenario_id && out.empty())
    IMAPSIM_FAIL(spec.path, ": no usable record with scenario_id '", *spec.scenario_id,
                 "' among ", reader.index() + 1, " records (", reader.skipped().size(),
                 " skipped as corrupt)");
  return out;
}

WomdTfRecordStream::WomdTfRecordStream(const std::string& path, const WomdTfRecordOptions& options)
    : reader_(path, {options.max_record_bytes, options.skip_corrupt}) {}

bool WomdTfRecordStream::next(Scenario& out) {
  while (reader_.next(buffer_)) {
    if (auto s = convert_record(reader_, buffer_)) {
      out = std::move(*s);
      return true;
    }
  }
  return false;
}

}  // namespace imapsim
