#include "env/io/lyft_zarr/lyft_zarr.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "env/core/error.h"
#include "env/io/lyft_zarr/zarr_array.h"

namespace imapsim {

namespace fs = std::filesystem;

namespace {

// l5kit's PERCEPTION_LABELS, used when the dataset's .zattrs carries no "labels".
const std::vector<std::string> kDefaultLabels = {
    "PERCEPTION_LABEL_NOT_SET", "PERCEPTION_LABEL_UNKNOWN", "PERCEPTION_LABEL_DONTCARE",
    "PERCEPTION_LABEL_CAR", "PERCEPTION_LABEL_VAN", "PERCEPTION_LABEL_TRAM",
    "PERCEPTION_LABEL_BUS", "PERCEPTION_LABEL_TRUCK", "PERCEPTION_LABEL_EMERGENCY_VEHICLE",
    "PERCEPTION_LABEL_OTHER_VEHICLE", "PERCEPTION_LABEL_BICYCLE", "PERCEPTION_LABEL_MOTORCYCLE",
    "PERCEPTION_LABEL_CYCLIST", "PERCEPTION_LABEL_MOTORCYCLIST", "PERCEPTION_LABEL_PEDESTRIAN",
    "PERCEPTION_LABEL_ANIMAL", "AVRESEARCH_LABEL_DONTCARE"};

AgentType type_of_label(const std::string& label) {
  static const std::vector<std::string> vehicles = {"CAR", "VAN", "TRAM", "BUS", "TRUCK",
                                                    "EMERGENCY_VEHICLE", "OTHER_VEHICLE"};
  static const std::vector<std::string> cyclists = {"BICYCLE", "MOTORCYCLE", "CYCLIST",
                                                    "MOTORCYCLIST"};
  constexpr std::string_view kPrefix = "PERCEPTION_LABEL_";
  if (!label.starts_with(kPrefix)) return AgentType::kOther;
  const std::string name = label.substr(kPrefix.size());
  if (std::find(vehicles.begin(), vehicles.end(), name) != vehicles.end()) return AgentType::kVehicle;
  if (std::find(cyclists.begin(), cyclists.end(), name) != cyclists.end()) return AgentType::kCyclist;
  if (name == "PEDESTRIAN") return AgentType::kPedestrian;
  return AgentType::kOther;
}

std::vector<std::string> read_labels(const fs::path& root) {
  const fs::path attrs = root / ".zattrs";
  if (!fs::is_regular_file(attrs)) return kDefaultLabels;
  std::ifstream in(attrs, std::ios::binary);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    IMAPSIM_FAIL(attrs.string(), ": not valid JSON: ", e.what());
  }
  if (!j.is_object() || !j.contains("labels")) return kDefaultLabels;
  if (!j["labels"].is_array()) IMAPSIM_FAIL(attrs.string(), ": 'labels' must be a list of strings");
  std::vector<std::string> labels;
  for (const auto& l : j["labels"]) {
    if (!l.is_string()) IMAPSIM_FAIL(attrs.string(), ": 'labels' must be a list of strings");
    labels.push_back(l.get<std::string>());
  }
  return labels;
}

// The arrays and fields one pass over a dataset needs, opened and checked once.
struct Dataset {
  fs::path root;
  ZarrArray scenes, frames, agents;
  const ZarrField &frame_interval, &timestamp, &agent_interval, &ego_translation, &ego_rotation;
  const ZarrField &centroid, &extent, &yaw, &velocity, &track_id, &label_probabilities;
  std::vector<std::string> labels;

  explicit Dataset(const fs::path& r)
      : root(r),
        scenes(open(r, "scenes")),
        frames(open(r, "frames")),
        agents(open(r, "agents")),
        frame_interval(scenes.field("frame_index_interval", 2)),
        timestamp(frames.field("timestamp")),
        agent_interval(frames.field("agent_index_interval", 2)),
        ego_translation(frames.field("ego_translation", 2)),
        ego_rotation(frames.field("ego_rotation", 9)),
        centroid(agents.field("centroid", 2)),
        extent(agents.field("extent", 2)),
        yaw(agents.field("yaw")),
        velocity(agents.field("velocity", 2)),
        track_id(agents.field("track_id")),
        label_probabilities(agents.field("label_probabilities")),
        labels(read_labels(r)) {
    if (labels.size() != label_probabilities.count())
      IMAPSIM_FAIL(root.string(), ": ", labels.size(), " labels but label_probabilities has ",
                   label_probabilities.count(), " entries");
  }
  // The field references point into the arrays above: never copy.
  Dataset(const Dataset&) = delete;
  Dataset& operator=(const Dataset&) = delete;

  static ZarrArray open(const fs::path& root, const char* name) {
    const fs::path dir = root / name;
    if (!fs::is_directory(dir))
      IMAPSIM_FAIL(root.string(), ": array '", name, "' is missing (no directory ", dir.string(), ")");
    return ZarrArray(dir);
  }
};

// Reads element k of a numeric field, failing on a non-finite value. The message is built only
// on failure: this runs for every field of every agent record.
double finite(const ZarrArray& array, const unsigned char* rec, std::int64_t index,
              const ZarrField& field, std::size_t k = 0) {
  const double v = ZarrArray::number(rec, field, k);
  if (!std::isfinite(v))
    IMAPSIM_FAIL(array.dir().string(), " record ", index, " ", field.name,
                 field.count() > 1 ? "[" + std::to_string(k) + "]" : std::string(), " is not finite (",
                 v, ")");
  return v;
}

struct TrackBuild {
  Track track;
  std::vector<double> lengths, widths;
  std::vector<double> label_sums;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  const double hi = *mid;
  return 0.5 * (hi + *std::max_element(v.begin(), mid));
}

Scenario load_scene(Dataset& d, std::int64_t scene_index, const LyftZarrOptions& options) {
  const std::string scene_where = d.root.string() + " scene " + std::to_string(scene_index);
  const unsigned char* sr = d.scenes.record(scene_index);
  const std::int64_t f0 = ZarrArray::integer(sr, d.frame_interval, 0);
  const std::int64_t f1 = ZarrArray::integer(sr, d.frame_interval, 1);
  if (f0 < 0 || f1 <= f0 || f1 > d.frames.size())
    IMAPSIM_FAIL(scene_where, ": frame_index_interval [", f0, ", ", f1,
                 ") is empty or outside the ", d.frames.size(), " frames");
  const int n = static_cast<int>(f1 - f0);
  if (f1 - f0 > 1'000'000) IMAPSIM_FAIL(scene_where, ": ", f1 - f0, " frames is implausible");

  Scenario s;
  s.name = d.root.filename().string() + ":" + std::to_string(scene_index);
  s.source = scene_where;
  s.num_steps = n;
  s.current_step = std::clamp(options.current_step, 0, n - 1);

  // Frames: ego pose, timestamps, agent ranges (frames are read in order: each chunk once).
  std::vector<std::int64_t> stamps(n);
  std::vector<std::pair<std::int64_t, std::int64_t>> ranges(n);
  TrackBuild ego;
  ego.track.id = kLyftEgoTrackId;
  ego.track.type = AgentType::kVehicle;
  ego.track.length_m = kLyftEgoLengthM;
  ego.track.width_m = kLyftEgoWidthM;
  ego.track.position_m.resize(n);
  ego.track.velocity_mps.resize(n);
  ego.track.heading_rad.resize(n);
  ego.track.valid.assign(n, 1);
  std::int64_t prev_end = -1;
  for (int k = 0; k < n; ++k) {
    const std::int64_t f = f0 + k;
    const unsigned char* fr = d.frames.record(f);
    stamps[k] = ZarrArray::integer(fr, d.timestamp);
    const std::int64_t a0 = ZarrArray::integer(fr, d.agent_interval, 0);
    const std::int64_t a1 = ZarrArray::integer(fr, d.agent_interval, 1);
    if (a0 < 0 || a1 < a0 || a1 > d.agents.size() || (prev_end >= 0 && a0 < prev_end))
      IMAPSIM_FAIL(d.frames.dir().string(), " record ", f, ": agent_index_interval [", a0, ", ", a1, ") is outside the ",
                   d.agents.size(), " agents or overlaps the previous frame's");
    prev_end = a1;
    ranges[k] = {a0, a1};
    ego.track.position_m[k] = {finite(d.frames, fr, f, d.ego_translation, 0),
                               finite(d.frames, fr, f, d.ego_translation, 1)};
    ego.track.heading_rad[k] = std::atan2(finite(d.frames, fr, f, d.ego_rotation, 3),
                                          finite(d.frames, fr, f, d.ego_rotation, 0));
  }
  for (int k = 1; k < n; ++k)
    if (stamps[k] <= stamps[k - 1])
      IMAPSIM_FAIL(d.frames.dir().string(), " record ", f0 + k, ": timestamp ", stamps[k],
                   " does not increase over the previous frame's ", stamps[k - 1]);
  if (n >= 2) s.dt_s = static_cast<double>(stamps[n - 1] - stamps[0]) * 1e-9 / (n - 1);
  auto time_s = [&](int k) { return static_cast<double>(stamps[k] - stamps[0]) * 1e-9; };
  for (int k = 0; k < n; ++k) {
    const int a = std::max(0, k - 1), b = std::min(n - 1, k + 1);
    if (a == b) continue;  // one frame: velocity unknown, left at zero
    const Vec2 dp = ego.track.position_m[b] - ego.track.position_m[a];
    ego.track.velocity_mps[k] = (1.0 / (time_s(b) - time_s(a))) * dp;
  }
  ego.track.goal_m = ego.track.position_m[n - 1];

  // Agents, frame by frame.
  std::vector<TrackBuild> others;
  std::unordered_map<std::int64_t, std::size_t> by_id;
  std::vector<int> seen_at;  // last step each track was seen, to catch duplicates in a frame
  const std::size_t num_labels = d.labels.size();
  for (int k = 0; k < n; ++k) {
    for (std::int64_t ai = ranges[k].first; ai < ranges[k].second; ++ai) {
      const unsigned char* ar = d.agents.record(ai);
      const std::int64_t id = ZarrArray::integer(ar, d.track_id);
      auto [it, inserted] = by_id.try_emplace(id, others.size());
      if (inserted) {
        TrackBuild t;
        t.track.id = id;
        t.track.position_m.assign(n, Vec2{});
        t.track.velocity_mps.assign(n, Vec2{});
        t.track.heading_rad.assign(n, 0.0);
        t.track.valid.assign(n, 0);
        t.label_sums.assign(num_labels, 0.0);
        others.push_back(std::move(t));
        seen_at.push_back(-1);
      }
      const std::size_t ti = it->second;
      if (seen_at[ti] == k)
        IMAPSIM_FAIL(d.agents.dir().string(), " record ", ai, ": track_id ", id, " appears twice in frame ", f0 + k);
      seen_at[ti] = k;
      Track& t = others[ti].track;
      t.valid[k] = 1;
      t.position_m[k] = {finite(d.agents, ar, ai, d.centroid, 0), finite(d.agents, ar, ai, d.centroid, 1)};
      t.heading_rad[k] = finite(d.agents, ar, ai, d.yaw);
      t.velocity_mps[k] = {finite(d.agents, ar, ai, d.velocity, 0), finite(d.agents, ar, ai, d.velocity, 1)};
      const double len = finite(d.agents, ar, ai, d.extent, 0);
      const double wid = finite(d.agents, ar, ai, d.extent, 1);
      if (len < 0 || wid < 0)
        IMAPSIM_FAIL(d.agents.dir().string(), " record ", ai, ": negative extent (", len, ", ", wid, ")");
      others[ti].lengths.push_back(len);
      others[ti].widths.push_back(wid);
      for (std::size_t l = 0; l < num_labels; ++l)
        others[ti].label_sums[l] += finite(d.agents, ar, ai, d.label_probabilities, l);
      t.goal_m = t.position_m[k];
    }
  }

  s.tracks.reserve(others.size() + 1);
  s.tracks.push_back(std::move(ego.track));
  for (auto& b : others) {
    b.track.length_m = median(b.lengths);
    b.track.width_m = median(b.widths);
    const auto best = std::max_element(b.label_sums.begin(), b.label_sums.end());
    b.track.type = type_of_label(d.labels[static_cast<std::size_t>(best - b.label_sums.begin())]);
    s.tracks.push_back(std::move(b.track));
  }
  s.metadata.sdc_track_index = 0;
  choose_ego(s);
  return s;
}

}  // namespace

LyftZarrSpec parse_lyft_zarr_spec(std::string_view spec_view) {
  const std::string spec(spec_view);
  std::error_code ec;
  if (fs::exists(spec, ec)) return {spec, std::nullopt};
  const auto slash = spec.find_last_of('/');
  const auto mark = spec.find_last_of(':');
  if (mark == std::string::npos || mark == 0 || (slash != std::string::npos && mark < slash))
    return {spec, std::nullopt};
  const std::string sel = spec.substr(mark + 1);
  std::int64_t index = -1;
  const auto [end, err] = std::from_chars(sel.data(), sel.data() + sel.size(), index);
  if (sel.empty() || err != std::errc() || end != sel.data() + sel.size() || index < 0)
    IMAPSIM_FAIL(spec, ": scene index '", sel, "' is not a non-negative integer");
  return {spec.substr(0, mark), index};
}

bool probe_lyft_zarr(const fs::path& path, std::string_view) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return false;
  for (const char* name : {"scenes", "frames", "agents"})
    if (fs::is_regular_file(path / name / ".zarray", ec)) return true;
  return false;
}

std::int64_t lyft_zarr_scene_count(const fs::path& path) {
  return ZarrArray(path / "scenes").size();
}

std::vector<Scenario> load_lyft_zarr(std::string_view spec_text, const LyftZarrOptions& options) {
  const LyftZarrSpec spec = parse_lyft_zarr_spec(spec_text);
  if (!fs::is_directory(spec.path))
    IMAPSIM_FAIL(spec.path.string(), ": not a directory (an l5kit zarr dataset is one)");
  Dataset d(spec.path);
  std::vector<Scenario> out;
  if (spec.scene) {
    if (*spec.scene >= d.scenes.size())
      IMAPSIM_FAIL(spec.path.string(), ": scene ", *spec.scene, " does not exist (",
                   d.scenes.size(), " scenes)");
    out.push_back(load_scene(d, *spec.scene, options));
    return out;
  }
  for (std::int64_t i = 0; i < d.scenes.size(); ++i) out.push_back(load_scene(d, i, options));
  return out;
}

}  // namespace imapsim
