#include "apps/eval/sim_agents_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>

#include "agents/episode_runner.h"
#include "apps/eval/closed_loop_config.h"
#include "apps/eval/parallel.h"
#include "env/core/error.h"
#include "env/env.h"

namespace imapsim::apps::eval::sim_agents {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kFormat = "imapsim-sim-agents/1";
constexpr const char* kConfigName = "wosac-2025";

ControllerSpec spec_of(const ControllerEntry& e) {
  ControllerSpec s;
  s.name = e.controller;
  if (!e.model.empty()) s.params["model"] = e.model;
  if (e.stochastic) s.params["mode"] = "sample";
  return s;
}

// The scene's simulated objects (valid at the start) and, among them, the scored ones.
struct SceneObjects {
  std::vector<int> tracks;     // track indices of the simulated objects
  std::vector<int> evaluated;  // indices into `tracks`
  std::string rule;
};

SceneObjects scene_objects(const Scenario& s, int start) {
  SceneObjects o;
  std::map<int, int> position;
  for (int i = 0; i < static_cast<int>(s.tracks.size()); ++i)
    if (s.tracks[i].valid_at(start)) position[i] = static_cast<int>(o.tracks.size()), o.tracks.push_back(i);
  std::set<int> scored;
  if (!s.metadata.tracks_to_predict.empty()) {
    o.rule = "sdc+tracks_to_predict";
    if (s.metadata.sdc_track_index) scored.insert(*s.metadata.sdc_track_index);
    for (int t : s.metadata.tracks_to_predict) scored.insert(t);
  } else {
    o.rule = "all_vehicles";
    for (int i : o.tracks)
      if (s.tracks[i].type == AgentType::kVehicle) scored.insert(i);
  }
  for (int i : scored)
    if (position.count(i)) o.evaluated.push_back(position[i]);
  return o;
}

// The rollout's trajectories: the log's history up to the start step, then the episode's states.
Trajectories rollout_trajectories(const Trajectories& log, const SceneObjects& objects, std::span<const EnvState> history,
                                  int start) {
  Trajectories tr = log;
  for (int i = 0; i < tr.num_objects; ++i) {
    const int track = objects.tracks[i];
    for (int t = start + 1; t < tr.num_steps; ++t) {
      const std::size_t k = tr.at(i, t);
      const int h = t - start;
      const bool present = h < static_cast<int>(history.size()) && history[h].present[track];
      tr.valid[k] = present;
      if (!present) continue;
      const AgentState& a = history[h].agents[track];
      tr.x[k] = a.x_m, tr.y[k] = a.y_m, tr.heading[k] = a.heading_rad();
    }
  }
  return tr;
}

struct Job {
  int row, scene;
};

// What every controller's cell of one scene shares: the scene in its ego frame, the simulated and
// scored objects, the log's trajectories and features, the map geometry. Built once per scene.
struct PreparedScene {
  Scenario scene;  // ego chosen, re-centred on the ego at the start step
  SceneObjects objects;
  Trajectories log;
  std::unique_ptr<SceneMap> map;
  RolloutFeatures log_features;
};

PreparedScene prepare_scene(const Scenario& original, const SimAgentsConfig& c) {
  PreparedScene p;
  p.scene = original;
  if (p.scene.ego_index < 0) choose_ego(p.scene);
  transform_scenario(p.scene, ego_frame(p.scene, c.start_step));  // what Env's recenter does
  p.objects = scene_objects(p.scene, c.start_step);
  p.log = logged_trajectories(p.scene, p.objects.tracks, c.start_step + c.steps + 1);
  p.map = std::make_unique<SceneMap>(p.scene);
  p.log_features = compute_features(p.log, p.log, p.objects.evaluated, c.start_step + 1, *p.map, p.scene.dt_s);
  return p;
}

// One (controller, scene) cell: its rollouts and their score.
SceneScore run_cell(const PreparedScene& p, const ControllerEntry& entry, const SimAgentsConfig& c, long& rollouts_run) {
  EnvConfig config = closed_loop_config("sim-agents", p.scene, c.start_step, c.steps, spec_of(entry),
                                        {AgentType::kVehicle, AgentType::kPedestrian, AgentType::kCyclist, AgentType::kOther},
                                        std::numeric_limits<double>::infinity());
  config.recenter = false;  // prepare_scene did
  Env env(config, p.scene);
  EpisodeRunner runner(env);
  const int runs = entry.stochastic ? c.rollouts : 1;
  std::vector<RolloutFeatures> features;
  std::vector<int> copies;
  for (int r = 0; r < runs; ++r) {
    runner.run(static_cast<std::uint64_t>(r));
    const Trajectories tr = rollout_trajectories(p.log, p.objects, env.history(), c.start_step);
    features.push_back(compute_features(tr, p.log, p.objects.evaluated, c.start_step + 1, *p.map, p.scene.dt_s));
    copies.push_back(entry.stochastic ? 1 : c.rollouts);
  }
  rollouts_run += runs;
  SceneScore score = score_scene(p.log_features, features, copies);
  score.scene = p.scene.name;
  return score;
}

// ---------------------------------------------------------------- JSON

nlohmann::json score_json(const SceneScore& s) {
  nlohmann::json j{{"scene", s.scene}, {"objects", s.objects}, {"metametric", s.metametric},
                   {"ade_m", s.ade_m}, {"min_ade_m", s.min_ade_m}, {"collision_rate", s.collision_rate},
                   {"offroad_rate", s.offroad_rate}, {"red_light_rate", s.red_light_rate}};
  for (int f = 0; f < kNumFeatures; ++f) j["likelihood"][std::string(kWosac2025[f].name)] = s.likelihood[f];
  return j;
}

// nlohmann writes NaN as null; read it back as NaN.
double number(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key)) IMAPSIM_FAIL(where, ": missing field '", key, "'");
  const auto& v = j.at(key);
  if (v.is_null()) return kNaN;
  if (!v.is_number()) IMAPSIM_FAIL(where, ": field '", key, "' is not a number");
  return v.get<double>();
}

SceneScore score_from_json(const nlohmann::json& j, const std::string& where) {
  SceneScore s;
  if (!j.contains("scene") || !j["scene"].is_string()) IMAPSIM_FAIL(where, ": missing field 'scene'");
  s.scene = j["scene"].get<std::string>();
  const std::string at = where + " scene " + s.scene;
  s.objects = static_cast<int>(number(j, "objects", at));
  s.metametric = number(j, "metametric", at);
  s.ade_m = number(j, "ade_m", at), s.min_ade_m = number(j, "min_ade_m", at);
  s.collision_rate = number(j, "collision_rate", at);
  s.offroad_rate = number(j, "offroad_rate", at);
  s.red_light_rate = number(j, "red_light_rate", at);
  if (!j.contains("likelihood") || !j["likelihood"].is_object()) IMAPSIM_FAIL(at, ": missing field 'likelihood'");
  for (int f = 0; f < kNumFeatures; ++f)
    s.likelihood[f] = number(j["likelihood"], std::string(kWosac2025[f].name).c_str(), at + " likelihood");
  s.bucket = buckets(s.likelihood);
  return s;
}

// ---------------------------------------------------------------- table

// Means over scenes of one quantity per row, with bootstrap draws shared by all rows.
class Bootstrap {
 public:
  Bootstrap(int scenes, int resamples, std::uint64_t seed) : draws_(resamples, std::vector<int>(scenes)) {
    std::mt19937_64 rng(seed);
    for (auto& d : draws_)
      for (auto& k : d) k = scenes > 0 ? static_cast<int>(rng() % static_cast<std::uint64_t>(scenes)) : 0;
  }
  static double mean(std::span<const double> v) {
    double s = 0.0;
    int n = 0;
    for (double x : v)
      if (std::isfinite(x)) s += x, ++n;
    return n ? s / n : kNaN;
  }
  // 2.5% and 97.5% percentiles of the resampled means.
  std::pair<double, double> interval(std::span<const double> v) const {
    std::vector<double> means;
    std::vector<double> sample(v.size());
    for (const auto& d : draws_) {
      for (std::size_t i = 0; i < d.size(); ++i) sample[i] = v[d[i]];
      const double m = mean(sample);
      if (std::isfinite(m)) means.push_back(m);
    }
    if (means.empty()) return {kNaN, kNaN};
    std::sort(means.begin(), means.end());
    auto at = [&](double q) { return means[std::min(means.size() - 1, static_cast<std::size_t>(q * (means.size() - 1) + 0.5))]; };
    return {at(0.025), at(0.975)};
  }

 private:
  std::vector<std::vector<int>> draws_;
};

using Getter = double (*)(const SceneScore&);

struct Column {
  std::string name;
  Getter get;
};

std::vector<Column> table_columns() {
  std::vector<Column> c = {
      {"metametric", [](const SceneScore& s) { return s.metametric; }},
      {"kinematic", [](const SceneScore& s) { return s.bucket[0]; }},
      {"interactive", [](const SceneScore& s) { return s.bucket[1]; }},
      {"map_based", [](const SceneScore& s) { return s.bucket[2]; }},
      {"min_ade_m", [](const SceneScore& s) { return s.min_ade_m; }},
      {"ade_m", [](const SceneScore& s) { return s.ade_m; }},
      {"collision_rate", [](const SceneScore& s) { return s.collision_rate; }},
      {"offroad_rate", [](const SceneScore& s) { return s.offroad_rate; }},
      {"red_light_rate", [](const SceneScore& s) { return s.red_light_rate; }},
  };
  return c;
}

std::vector<double> column_values(const ControllerRow& row, Getter get) {
  std::vector<double> v;
  for (const auto& s : row.scenes) v.push_back(get(s));
  return v;
}

std::vector<double> feature_values(const ControllerRow& row, int f) {
  std::vector<double> v;
  for (const auto& s : row.scenes) v.push_back(s.likelihood[f]);
  return v;
}

std::vector<int> compared_rows(const SimAgentsReport& r, const TableOptions& o) {
  std::vector<int> out;
  auto find = [&](const std::string& label) {
    for (int i = 0; i < static_cast<int>(r.rows.size()); ++i)
      if (r.rows[i].entry.label == label) return i;
    return -1;
  };
  if (o.compare_to.empty()) {
    for (const char* name : {"constant_velocity", "idm"})
      if (find(name) >= 0) out.push_back(find(name));
  } else {
    for (const auto& label : o.compare_to) {
      const int i = find(label);
      if (i < 0) IMAPSIM_FAIL("sim-agents table: --compare-to names row '", label, "', which the report does not have");
      out.push_back(i);
    }
  }
  return out;
}

void check_aligned(const SimAgentsReport& r) {
  for (const auto& row : r.rows) {
    if (row.scenes.size() != r.rows.front().scenes.size())
      IMAPSIM_FAIL("sim-agents table: row ", row.entry.label, " has ", row.scenes.size(), " scenes, row ",
                   r.rows.front().entry.label, " ", r.rows.front().scenes.size());
    for (std::size_t k = 0; k < row.scenes.size(); ++k)
      if (row.scenes[k].scene != r.rows.front().scenes[k].scene)
        IMAPSIM_FAIL("sim-agents table: rows ", row.entry.label, " and ", r.rows.front().entry.label,
                     " list different scenes at position ", k);
  }
}

}  // namespace

std::vector<ControllerEntry> parse_controllers(const std::vector<std::string>& entries, const std::string& default_model) {
  std::vector<ControllerEntry> out;
  std::set<std::string> labels;
  for (const auto& raw : entries) {
    ControllerEntry e;
    std::string name = raw, model;
    if (const auto eq = raw.find('='); eq != std::string::npos) name = raw.substr(0, eq), model = raw.substr(eq + 1);
    if (name.empty()) IMAPSIM_FAIL("--controllers: empty controller name in '", raw, "'");
    e.stochastic = name == "imap_sample";
    e.controller = e.stochastic ? "imap" : name;
    if (e.controller == "imap") {
      e.model = model.empty() ? default_model : model;
      if (e.model.empty()) IMAPSIM_FAIL("--controllers: '", raw, "' needs a model file (--model or ", name, "=PATH)");
      e.label = name + " (" + std::filesystem::path(e.model).stem().string() + ")";
    } else {
      if (!model.empty()) IMAPSIM_FAIL("--controllers: '", raw, "': only imap and imap_sample take a model file");
      e.label = name;
    }
    if (!labels.insert(e.label).second) IMAPSIM_FAIL("--controllers: '", raw, "' is listed twice");
    out.push_back(e);
  }
  if (out.empty()) IMAPSIM_FAIL("--controllers: no controller given");
  return out;
}

SimAgentsReport run_sim_agents(const std::vector<Scenario>& all, const SimAgentsConfig& c) {
  if (c.controllers.empty()) IMAPSIM_FAIL("eval sim-agents: no controller given");
  if (c.rollouts < 1) IMAPSIM_FAIL("eval sim-agents: --rollouts must be at least 1, got ", c.rollouts);
  if (c.steps < 2) IMAPSIM_FAIL("eval sim-agents: --steps must be at least 2, got ", c.steps);
  if (c.start_step < 1) IMAPSIM_FAIL("eval sim-agents: the start step must be at least 1 (a step of history), got ", c.start_step);
  if (c.shard_count < 1 || c.shard_index < 0 || c.shard_index >= c.shard_count)
    IMAPSIM_FAIL("eval sim-agents: shard ", c.shard_index, "/", c.shard_count, " is not a shard (want I/N with 0 <= I < N)");
  std::vector<const Scenario*> sorted;
  for (const auto& s : all) sorted.push_back(&s);
  std::stable_sort(sorted.begin(), sorted.end(), [](const Scenario* a, const Scenario* b) { return a->name < b->name; });
  for (std::size_t k = 1; k < sorted.size(); ++k)
    if (sorted[k]->name == sorted[k - 1]->name)
      IMAPSIM_FAIL("eval sim-agents: two scenes are named ", sorted[k]->name, " (", sorted[k - 1]->source, ", ",
                   sorted[k]->source, "); shards and merges need unique names");

  SimAgentsReport report;
  report.rollouts = c.rollouts, report.start_step = c.start_step, report.steps = c.steps;
  report.shard_index = c.shard_index, report.shard_count = c.shard_count;
  // The shard's scenes with a long enough log and a map are prepared (in parallel); those with
  // no scored object left are then skipped too.
  std::vector<const Scenario*> candidates;
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    if (static_cast<int>(k % c.shard_count) != c.shard_index) continue;
    const Scenario& s = *sorted[k];
    SceneNote note;
    note.scene = s.name;
    if (s.num_steps < c.start_step + c.steps + 1) {
      note.skipped = "the log has " + std::to_string(s.num_steps) + " steps, the episode needs " +
                     std::to_string(c.start_step + c.steps + 1);
    } else if (s.road_graph.of_type(RoadType::kRoadEdge).empty()) {
      note.skipped = "no road edges (the map features are undefined)";
    } else {
      candidates.push_back(&s);
    }
    report.notes.push_back(note);
  }
  std::vector<PreparedScene> prepared(candidates.size());
  run_jobs(c.threads, candidates.size(), [&](std::size_t k) { prepared[k] = prepare_scene(*candidates[k], c); });
  std::vector<const PreparedScene*> scored;
  for (const PreparedScene& p : prepared) {
    SceneNote& note = *std::find_if(report.notes.begin(), report.notes.end(),
                                    [&](const SceneNote& n) { return n.scene == p.scene.name; });
    note.evaluated_rule = p.objects.rule;
    note.evaluated = static_cast<int>(p.objects.evaluated.size());
    note.simulated = static_cast<int>(p.objects.tracks.size());
    note.signals_exact = p.map->fences.exact(), note.signals_by_position = p.map->fences.by_position();
    note.signals_untied = p.map->fences.untied();
    if (p.objects.evaluated.empty()) note.skipped = "no scored object is valid at the start step";
    else scored.push_back(&p);
  }

  report.rows.resize(c.controllers.size());
  for (std::size_t r = 0; r < c.controllers.size(); ++r) {
    report.rows[r].entry = c.controllers[r];
    report.rows[r].scenes.resize(scored.size());
  }
  std::vector<Job> jobs;
  for (int r = 0; r < static_cast<int>(c.controllers.size()); ++r)
    for (int s = 0; s < static_cast<int>(scored.size()); ++s) jobs.push_back({r, s});
  // Cells are independent, so the table does not depend on the thread count.
  std::vector<long> runs(jobs.size(), 0);
  std::vector<double> wall(jobs.size(), 0.0);
  run_jobs(c.threads, jobs.size(), [&](std::size_t j) {
    const auto t0 = std::chrono::steady_clock::now();
    const Job& job = jobs[j];
    report.rows[job.row].scenes[job.scene] = run_cell(*scored[job.scene], c.controllers[job.row], c, runs[j]);
    wall[j] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    report.rows[jobs[j].row].rollouts_run += runs[j];
    report.rows[jobs[j].row].wall_s += wall[j];
  }
  return report;
}

SimAgentsReport merge_reports(const std::vector<SimAgentsReport>& parts) {
  if (parts.empty()) IMAPSIM_FAIL("eval merge: no report given");
  const SimAgentsReport& first = parts.front();
  SimAgentsReport out;
  out.rollouts = first.rollouts, out.start_step = first.start_step, out.steps = first.steps;
  out.shard_index = 0, out.shard_count = 1;
  out.rows.resize(first.rows.size());
  for (std::size_t r = 0; r < first.rows.size(); ++r) out.rows[r].entry = first.rows[r].entry;
  std::set<std::string> seen;
  // Scene name -> (part, position among that part's scored scenes).
  std::map<std::string, std::pair<int, int>> scored;
  std::map<std::string, SceneNote> notes;
  for (int p = 0; p < static_cast<int>(parts.size()); ++p) {
    const SimAgentsReport& part = parts[p];
    if (part.rollouts != first.rollouts || part.start_step != first.start_step || part.steps != first.steps)
      IMAPSIM_FAIL("eval merge: part ", p + 1, " was run with rollouts ", part.rollouts, ", start ", part.start_step,
                   ", steps ", part.steps, "; part 1 with ", first.rollouts, ", ", first.start_step, ", ", first.steps);
    if (part.rows.size() != first.rows.size())
      IMAPSIM_FAIL("eval merge: part ", p + 1, " has ", part.rows.size(), " rows, part 1 ", first.rows.size());
    for (std::size_t r = 0; r < part.rows.size(); ++r)
      if (part.rows[r].entry.label != first.rows[r].entry.label || part.rows[r].entry.model != first.rows[r].entry.model)
        IMAPSIM_FAIL("eval merge: row ", r + 1, " of part ", p + 1, " is ", part.rows[r].entry.label, ", of part 1 ",
                     first.rows[r].entry.label);
    int position = 0;
    for (const auto& note : part.notes) {
      if (!seen.insert(note.scene).second) IMAPSIM_FAIL("eval merge: scene ", note.scene, " is in two parts");
      notes[note.scene] = note;
      if (note.skipped.empty()) scored[note.scene] = {p, position++};
    }
    for (std::size_t r = 0; r < part.rows.size(); ++r) {
      out.rows[r].rollouts_run += part.rows[r].rollouts_run;
      out.rows[r].wall_s += part.rows[r].wall_s;
      if (static_cast<int>(part.rows[r].scenes.size()) != position)
        IMAPSIM_FAIL("eval merge: row ", part.rows[r].entry.label, " of part ", p + 1, " has ",
                     part.rows[r].scenes.size(), " scenes, its notes ", position, " scored ones");
    }
  }
  for (const auto& [name, note] : notes) {  // std::map: sorted by name, as run_sim_agents sorts
    out.notes.push_back(note);
    const auto it = scored.find(name);
    if (it == scored.end()) continue;
    for (std::size_t r = 0; r < out.rows.size(); ++r)
      out.rows[r].scenes.push_back(parts[it->second.first].rows[r].scenes[it->second.second]);
  }
  return out;
}

nlohmann::json report_json(const SimAgentsReport& r) {
  nlohmann::json j;
  j["format"] = kFormat;
  j["config"] = kConfigName;
  j["rollouts"] = r.rollouts, j["start_step"] = r.start_step, j["steps"] = r.steps;
  j["shard"] = {{"index", r.shard_index}, {"count", r.shard_count}};
  j["scenes"] = nlohmann::json::array();
  for (const auto& n : r.notes)
    j["scenes"].push_back({{"scene", n.scene}, {"skipped", n.skipped}, {"evaluated_rule", n.evaluated_rule},
                           {"evaluated", n.evaluated}, {"simulated", n.simulated},
                           {"signals_exact", n.signals_exact}, {"signals_by_position", n.signals_by_position},
                           {"signals_untied", n.signals_untied}});
  j["rows"] = nlohmann::json::array();
  for (const auto& row : r.rows) {
    nlohmann::json jr{{"label", row.entry.label}, {"controller", row.entry.controller}, {"model", row.entry.model},
                      {"stochastic", row.entry.stochastic}, {"rollouts_run", row.rollouts_run}, {"wall_s", row.wall_s}};
    jr["scenes"] = nlohmann::json::array();
    for (const auto& s : row.scenes) jr["scenes"].push_back(score_json(s));
    j["rows"].push_back(jr);
  }
  return j;
}

SimAgentsReport report_from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat)
    IMAPSIM_FAIL(source, ": not a sim-agents report (want \"format\": \"", kFormat, "\"; write one with eval sim-agents --json)");
  if (!j.contains("config") || j["config"] != kConfigName)
    IMAPSIM_FAIL(source, ": scored with another configuration than ", kConfigName);
  SimAgentsReport r;
  r.rollouts = static_cast<int>(number(j, "rollouts", source));
  r.start_step = static_cast<int>(number(j, "start_step", source));
  r.steps = static_cast<int>(number(j, "steps", source));
  if (!j.contains("shard") || !j["shard"].is_object()) IMAPSIM_FAIL(source, ": missing field 'shard'");
  r.shard_index = static_cast<int>(number(j["shard"], "index", source + " shard"));
  r.shard_count = static_cast<int>(number(j["shard"], "count", source + " shard"));
  if (!j.contains("scenes") || !j["scenes"].is_array()) IMAPSIM_FAIL(source, ": missing array 'scenes'");
  for (const auto& n : j["scenes"]) {
    SceneNote note;
    if (!n.contains("scene") || !n["scene"].is_string()) IMAPSIM_FAIL(source, ": a scene note has no 'scene'");
    note.scene = n["scene"].get<std::string>();
    const std::string at = source + " scene " + note.scene;
    note.skipped = n.value("skipped", "");
    note.evaluated_rule = n.value("evaluated_rule", "");
    note.evaluated = static_cast<int>(number(n, "evaluated", at));
    note.simulated = static_cast<int>(number(n, "simulated", at));
    note.signals_exact = static_cast<int>(number(n, "signals_exact", at));
    note.signals_by_position = static_cast<int>(number(n, "signals_by_position", at));
    note.signals_untied = static_cast<int>(number(n, "signals_untied", at));
    r.notes.push_back(note);
  }
  if (!j.contains("rows") || !j["rows"].is_array()) IMAPSIM_FAIL(source, ": missing array 'rows'");
  for (const auto& jr : j["rows"]) {
    ControllerRow row;
    if (!jr.contains("label") || !jr["label"].is_string()) IMAPSIM_FAIL(source, ": a row has no 'label'");
    row.entry.label = jr["label"].get<std::string>();
    const std::string at = source + " row " + row.entry.label;
    row.entry.controller = jr.value("controller", "");
    row.entry.model = jr.value("model", "");
    row.entry.stochastic = jr.value("stochastic", false);
    row.rollouts_run = static_cast<long>(number(jr, "rollouts_run", at));
    row.wall_s = number(jr, "wall_s", at);
    if (!jr.contains("scenes") || !jr["scenes"].is_array()) IMAPSIM_FAIL(at, ": missing array 'scenes'");
    for (const auto& s : jr["scenes"]) row.scenes.push_back(score_from_json(s, at));
    r.rows.push_back(std::move(row));
  }
  return r;
}

nlohmann::json table_json(const SimAgentsReport& r, const TableOptions& o) {
  check_aligned(r);
  const int scenes = r.rows.empty() ? 0 : static_cast<int>(r.rows.front().scenes.size());
  const Bootstrap boot(scenes, o.resamples, o.seed);
  nlohmann::json j;
  j["scenes_scored"] = scenes;
  j["bootstrap"] = {{"resamples", o.resamples}, {"seed", o.seed}, {"level", 0.95}};
  j["rows"] = nlohmann::json::array();
  for (const auto& row : r.rows) {
    nlohmann::json jr{{"label", row.entry.label}};
    for (const auto& col : table_columns()) {
      const auto v = column_values(row, col.get);
      const auto [lo, hi] = boot.interval(v);
      jr[col.name] = {{"mean", Bootstrap::mean(v)}, {"lo", lo}, {"hi", hi}};
    }
    for (int f = 0; f < kNumFeatures; ++f) {
      const auto v = feature_values(row, f);
      const auto [lo, hi] = boot.interval(v);
      jr["likelihood"][std::string(kWosac2025[f].name)] = {{"mean", Bootstrap::mean(v)}, {"lo", lo}, {"hi", hi}};
    }
    j["rows"].push_back(jr);
  }
  j["paired_metametric"] = nlohmann::json::array();
  for (int b : compared_rows(r, o))
    for (const auto& row : r.rows) {
      if (row.entry.label == r.rows[b].entry.label) continue;
      std::vector<double> d;
      for (int k = 0; k < scenes; ++k) d.push_back(row.scenes[k].metametric - r.rows[b].scenes[k].metametric);
      const auto [lo, hi] = boot.interval(d);
      j["paired_metametric"].push_back(
          {{"row", row.entry.label}, {"minus", r.rows[b].entry.label}, {"mean", Bootstrap::mean(d)}, {"lo", lo}, {"hi", hi}});
    }
  return j;
}

std::string format_table(const SimAgentsReport& r, const nlohmann::json& t) {
  std::ostringstream out;
  int skipped = 0, all_vehicles = 0, exact = 0, by_position = 0, untied = 0;
  std::map<std::string, int> reasons;
  for (const auto& n : r.notes) {
    if (!n.skipped.empty()) {
      ++skipped, ++reasons[n.skipped];
      continue;
    }
    all_vehicles += n.evaluated_rule == "all_vehicles";
    exact += n.signals_exact, by_position += n.signals_by_position, untied += n.signals_untied;
  }
  const int scored = t["scenes_scored"].get<int>();
  out << "sim agents (WOSAC 2025 meta-metric): " << scored << " scenes scored of " << r.notes.size();
  if (r.shard_count > 1) out << " (shard " << r.shard_index << "/" << r.shard_count << ")";
  out << "; " << r.rollouts << " rollouts of " << r.steps << " steps from step " << r.start_step
      << "; every object valid at the start step simulated\n";
  for (const auto& [why, n] : reasons) out << "  skipped " << n << ": " << why << "\n";
  out << "  scored objects: the SDC and tracks_to_predict in " << scored - all_vehicles
      << " scenes, every simulated vehicle in " << all_vehicles << " (their files name none)\n";
  out << "  traffic lights: " << exact << " tied to their lane by id, " << by_position
      << " by stop-point position (the file's lane ids name no lane there), " << untied << " near no lane (ignored)\n";
  out << "  features in 2-D (the data has no heights); where they differ from Waymo's scorer: docs/sim_agents.md\n";
  out << "  means over scenes [95% bootstrap interval, " << t["bootstrap"]["resamples"].get<int>() << " resamples]\n\n";

  auto cell = [](const nlohmann::json& m, int precision) {
    std::ostringstream c;
    c << std::fixed << std::setprecision(precision);
    if (m["mean"].is_null()) return std::string("n/a");
    c << m["mean"].get<double>();
    if (!m["lo"].is_null()) c << " [" << m["lo"].get<double>() << "," << m["hi"].get<double>() << "]";
    return c.str();
  };
  std::size_t width = 10;
  for (const auto& row : r.rows) width = std::max(width, row.entry.label.size() + 2);
  out << std::left << std::setw(width) << "controller" << std::setw(23) << "meta-metric" << std::setw(23) << "kinematic"
      << std::setw(23) << "interactive" << std::setw(23) << "map" << std::setw(20) << "minADE (m)" << "rollouts\n";
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const auto& jr = t["rows"][i];
    out << std::left << std::setw(width) << r.rows[i].entry.label << std::setw(23) << cell(jr["metametric"], 4)
        << std::setw(23) << cell(jr["kinematic"], 4) << std::setw(23) << cell(jr["interactive"], 4) << std::setw(23)
        << cell(jr["map_based"], 4) << std::setw(20) << cell(jr["min_ade_m"], 2)
        << (r.rows[i].entry.stochastic ? "sampled" : "1, counted " + std::to_string(r.rollouts)) << "\n";
  }
  out << "\nfeature likelihoods (weight)\n" << std::left << std::setw(width) << "controller";
  const char* short_names[kNumFeatures] = {"speed", "accel", "ang.speed", "ang.accel", "dist.obj",
                                           "collision", "TTC", "dist.edge", "offroad", "red light"};
  for (int f = 0; f < kNumFeatures; ++f) {
    std::ostringstream h;
    h << short_names[f] << " " << std::setprecision(2) << kWosac2025[f].weight;
    out << std::setw(15) << h.str();
  }
  out << "\n";
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    out << std::left << std::setw(width) << r.rows[i].entry.label;
    for (int f = 0; f < kNumFeatures; ++f) {
      const auto& m = t["rows"][i]["likelihood"][std::string(kWosac2025[f].name)];
      std::ostringstream c;
      if (m["mean"].is_null()) c << "n/a";
      else c << std::fixed << std::setprecision(4) << m["mean"].get<double>();
      out << std::setw(15) << c.str();
    }
    out << "\n";
  }
  out << "\nsimulated event rates (share of rollout x object pairs) and ADE\n" << std::left << std::setw(width)
      << "controller" << std::setw(12) << "collision" << std::setw(12) << "offroad" << std::setw(12) << "red light"
      << "ADE (m)\n";
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const auto& jr = t["rows"][i];
    auto v = [&](const char* k) {
      std::ostringstream c;
      if (jr[k]["mean"].is_null()) c << "n/a";
      else c << std::fixed << std::setprecision(3) << jr[k]["mean"].get<double>();
      return c.str();
    };
    out << std::left << std::setw(width) << r.rows[i].entry.label << std::setw(12) << v("collision_rate") << std::setw(12)
        << v("offroad_rate") << std::setw(12) << v("red_light_rate") << v("ade_m") << "\n";
  }
  if (!t["paired_metametric"].empty()) {
    out << "\npaired differences of the meta-metric over the same scenes (> 0: the row is more realistic)\n";
    for (const auto& p : t["paired_metametric"]) {
      std::ostringstream c;
      if (p["mean"].is_null()) c << "n/a";
      else c << std::fixed << std::setprecision(4) << std::showpos << p["mean"].get<double>();
      if (!p["lo"].is_null()) c << " [" << p["lo"].get<double>() << "," << p["hi"].get<double>() << "]";
      out << "  " << std::left << std::setw(width) << p["row"].get<std::string>() << " - " << std::setw(width)
          << p["minus"].get<std::string>() << c.str() << "\n";
    }
  }
  return out.str();
}

}  // namespace imapsim::apps::eval::sim_agents
