#include "apps/eval/prediction_eval.h"

#include <algorithm>
#include <tuple>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "env/core/error.h"
#include "learning/torch_unicycle.h"

namespace imapsim::eval {

learning::WindowDataset evaluation_windows(std::vector<Scenario> scenes, const PredictionEvalConfig& c) {
  const int first = c.window.history_steps;
  return learning::WindowDataset(std::move(scenes), c.window, first, c.all_windows ? 60 : first, 1);
}

void evaluate_row(learning::Predictor& predictor, const learning::WindowDataset& data, const PredictionEvalConfig& c,
                  RowResult& row) {
  const auto start = std::chrono::steady_clock::now();
  row.sums.assign(data.num_scenes(), SceneSums{});
  const int current = c.window.history_steps;
  const learning::WindowConfig* trained = predictor.trained_window();
  for (std::size_t first = 0; first < data.size(); first += c.batch_size) {
    const std::size_t n = std::min<std::size_t>(c.batch_size, data.size() - first);
    std::vector<std::size_t> idx(n);
    std::iota(idx.begin(), idx.end(), first);
    std::vector<int> scene_of_row(n);
    for (std::size_t i = 0; i < n; ++i) scene_of_row[i] = data.window(idx[i]).scene;
    const auto batch = data.batch(idx);
    const long agents = batch.states.size(1);
    std::vector<std::uint8_t> on_lane(n * agents, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const auto& w = data.window(idx[i]);
      const auto tracks = data.window_agents(idx[i]);
      for (std::size_t ai = 0; ai < tracks.size() && static_cast<long>(ai) < agents; ++ai)
        on_lane[i * agents + ai] = ends_on_lane(data.scene(w.scene), tracks[ai], w.t0 + c.window.horizon, c.selection);
    }
    learning::PredictionScene scene;
    scene.scene = batch;
    scene.current = current;
    scene.history_steps = trained ? trained->history_steps : c.window.history_steps;
    predictor.prepare(scene, c.window.horizon);
    const auto pred = predictor.predict_all().states.narrow(-1, learning::kX, 2);
    accumulate_errors(batch, pred, current, scene_of_row, c.selection, row.sums, on_lane);
  }
  row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

namespace {

std::string fmt(double v, int prec = 2) {
  if (!std::isfinite(v)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

std::string pad(const std::string& s, std::size_t w) { return s.size() >= w ? s : s + std::string(w - s.size(), ' '); }
std::string lpad(const std::string& s, std::size_t w) { return s.size() >= w ? s : std::string(w - s.size(), ' ') + s; }

std::string with_interval(double mean, const Interval& ci) {
  if (!std::isfinite(mean)) return "n/a";
  return fmt(mean) + " [" + fmt(ci.lo) + "," + fmt(ci.hi) + "]";
}

// The row each available row is compared with: the nearest available row above it.
int previous_available(const PredictionReport& r, int i) {
  for (int j = i - 1; j >= 0; --j)
    if (r.rows[j].available) return j;
  return -1;
}

}  // namespace

std::string format_report(const PredictionReport& r, const SceneBootstrap& boot) {
  std::ostringstream out;
  out << "Prediction at 3 s on " << r.data << ": " << r.scenes << " scenes, " << r.windows << " windows ("
      << (r.all_windows ? "start steps 10..60" : "start step 10") << "), single mode\n";
  if (!r.data_has_map) out << "The data has no map: map models run with an empty map.\n";
  if (!r.rows.empty() && r.rows.front().available) {
    const auto& s = r.rows.front().sums;
    out << "Agents scored: ego " << column_mean(s, kEgo).count << ", others " << column_mean(s, kOthers).count
        << ", others moving > 1 m/s " << column_mean(s, kMoving).count << "\n";
  }
  out << "Others columns: mean [95% bootstrap interval over scenes, " << r.bootstrap_resamples << " resamples]\n";
  if (r.scenes < 10)
    out << "Only " << r.scenes << " scene(s): intervals over scenes say little (none at all for one scene).\n";
  out << "\n";
  const std::size_t w0 = 16, w1 = 8, w2 = 19;
  out << pad("model", w0) << lpad("ADE^e", w1) << lpad("FDE^e", w1) << "  " << pad("ADE^-e", w2) << pad("FDE^-e", w2)
      << pad("ADE^-e(>1m/s)", w2) << pad("FDE^-e(>1m/s)", w2) << "\n";
  for (const auto& row : r.rows) {
    out << pad(row.spec.label, w0);
    if (!row.available) {
      out << "  n/a: " << row.note << "\n";
      continue;
    }
    const auto ego = column_mean(row.sums, kEgo), oth = column_mean(row.sums, kOthers),
               mov = column_mean(row.sums, kMoving);
    // The ego of SAMPP*(plan) follows its given logged future: no prediction to score.
    const bool ego_given = row.spec.ego_future_is_input;
    out << lpad(ego_given ? "input" : fmt(ego.ade), w1) << lpad(ego_given ? "input" : fmt(ego.fde), w1) << "  "
        << pad(with_interval(oth.ade, boot.interval(row.sums, kOthers, false)), w2)
        << pad(with_interval(oth.fde, boot.interval(row.sums, kOthers, true)), w2)
        << pad(with_interval(mov.ade, boot.interval(row.sums, kMoving, false)), w2)
        << pad(with_interval(mov.fde, boot.interval(row.sums, kMoving, true)), w2);
    if (!row.note.empty()) out << "  (" << row.note << ")";
    out << "\n";
  }
  out << "\nPer group, FDE at 3 s in m [95% interval] (agents): moving ego (> 1 m/s); moving others whose logged\n"
         "3 s end point is within 2 m of a lane centre line (on lane map) or not; pedestrians among the others\n";
  out << pad("model", w0) << pad("FDE^e(>1m/s)", w2 + 8) << pad("FDE^-e on lane map", w2 + 8)
      << pad("FDE^-e off lane map", w2 + 8) << pad("FDE pedestrians", w2 + 8) << "\n";
  for (const auto& row : r.rows) {
    if (!row.available) continue;
    out << pad(row.spec.label, w0);
    for (Column c : {kEgoMoving, kMovingOnLane, kMovingOffLane, kPedestrians}) {
      if (c == kEgoMoving && row.spec.ego_future_is_input) {
        out << pad("input (given)", w2 + 8);
        continue;
      }
      const auto m = column_mean(row.sums, c);
      out << pad(with_interval(m.fde, boot.interval(row.sums, c, true)) + " (" + std::to_string(m.count) + ")", w2 + 8);
    }
    out << "\n";
  }
  out << "\nPaired differences, row minus the row above (95% bootstrap over scenes; < 0 is better):\n";
  for (int i = 0; i < static_cast<int>(r.rows.size()); ++i) {
    const int j = previous_available(r, i);
    if (!r.rows[i].available || j < 0) continue;
    const auto& a = r.rows[i].sums;
    const auto& b = r.rows[j].sums;
    auto diff = [&](Column c, bool fde) {
      const auto ma = column_mean(a, c), mb = column_mean(b, c);
      const double d = fde ? ma.fde - mb.fde : ma.ade - mb.ade;
      const auto ci = boot.paired_difference(a, b, c, fde);
      char buf[96];
      std::snprintf(buf, sizeof buf, "%+.3f [%+.3f,%+.3f]", d, ci.lo, ci.hi);
      return std::string(buf);
    };
    out << "  " << pad(r.rows[i].spec.label + " vs " + r.rows[j].spec.label, 32) << " FDE^-e " << diff(kOthers, true)
        << "   FDE^-e(>1m/s) " << diff(kMoving, true) << "\n";
  }
  return out.str();
}

nlohmann::json report_json(const PredictionReport& r, const SceneBootstrap& boot) {
  using nlohmann::json;
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  auto interval = [&](const Interval& ci) { return json::array({num(ci.lo), num(ci.hi)}); };
  json rows = json::array();
  for (int i = 0; i < static_cast<int>(r.rows.size()); ++i) {
    const auto& row = r.rows[i];
    json j = {{"model", row.spec.key}, {"label", row.spec.label}, {"file", row.file},
              {"available", row.available}, {"note", row.note}};
    for (int c = 0; c < kNumColumns; ++c) {
      const auto col = static_cast<Column>(c);
      const std::string name = column_name(col);
      const bool ego_given = row.spec.ego_future_is_input && (col == kEgo || col == kEgoMoving);
      if (!row.available || ego_given) {
        j["ade_" + name] = nullptr, j["fde_" + name] = nullptr;
        continue;
      }
      const auto m = column_mean(row.sums, col);
      j["ade_" + name] = num(m.ade);
      j["fde_" + name] = num(m.fde);
      j["count_" + name] = m.count;
      j["ade_" + name + "_ci95"] = interval(boot.interval(row.sums, col, false));
      j["fde_" + name + "_ci95"] = interval(boot.interval(row.sums, col, true));
    }
    const int prev = previous_available(r, i);
    if (row.available && prev >= 0) {
      j["paired_vs"] = r.rows[prev].spec.key;
      for (int c = 1; c < kNumColumns; ++c) {
        const auto col = static_cast<Column>(c);
        const std::string name = column_name(col);
        j["fde_" + name + "_minus_prev_ci95"] = interval(boot.paired_difference(row.sums, r.rows[prev].sums, col, true));
        j["ade_" + name + "_minus_prev_ci95"] = interval(boot.paired_difference(row.sums, r.rows[prev].sums, col, false));
      }
    }
    j["ego_future_is_input"] = row.spec.ego_future_is_input;
    j["seconds"] = row.seconds;
    rows.push_back(std::move(j));
  }
  return {{"data", r.data}, {"scenes", r.scenes}, {"windows", r.windows}, {"all_windows", r.all_windows},
          {"data_has_map", r.data_has_map}, {"bootstrap_resamples", r.bootstrap_resamples}, {"rows", rows}};
}

nlohmann::json shard_json(const PredictionReport& report, const learning::WindowDataset& data) {
  nlohmann::json j;
  j["scenes"] = nlohmann::json::array();
  for (std::size_t s = 0; s < data.num_scenes(); ++s) j["scenes"].push_back(data.scene(static_cast<int>(s)).name);
  j["windows"] = report.windows;
  j["data_has_map"] = report.data_has_map;
  j["rows"] = nlohmann::json::array();
  for (const auto& row : report.rows) {
    nlohmann::json sums = nlohmann::json::array();
    for (const auto& scene : row.sums) {
      nlohmann::json columns = nlohmann::json::array();
      for (const auto& c : scene) columns.push_back({c.ade, c.fde, c.count});
      sums.push_back(columns);
    }
    j["rows"].push_back({{"key", row.spec.key}, {"available", row.available}, {"note", row.note},
                         {"seconds", row.seconds}, {"sums", sums}});
  }
  return j;
}

PredictionReport merge_shards(const PredictionReport& like, const std::vector<nlohmann::json>& shards,
                              const std::map<std::string, int>& load_order) {
  PredictionReport out = like;
  // (load position, shard, position in the shard) of every scene.
  std::vector<std::tuple<int, std::size_t, std::size_t>> scenes;
  out.windows = 0;
  out.data_has_map = false;
  for (std::size_t r = 0; r < shards.size(); ++r) {
    const auto& names = shards[r].at("scenes");
    for (std::size_t k = 0; k < names.size(); ++k) {
      const auto it = load_order.find(names[k].get<std::string>());
      if (it == load_order.end()) IMAPSIM_FAIL("eval prediction: rank ", r, " scored scene ", names[k], ", which rank 0 did not load");
      scenes.emplace_back(it->second, r, k);
    }
    out.windows += shards[r].at("windows").get<long>();
    out.data_has_map = out.data_has_map || shards[r].at("data_has_map").get<bool>();
    if (shards[r].at("rows").size() != out.rows.size())
      IMAPSIM_FAIL("eval prediction: rank ", r, " has ", shards[r].at("rows").size(), " rows, rank 0 ", out.rows.size());
  }
  std::sort(scenes.begin(), scenes.end());
  out.scenes = static_cast<int>(scenes.size());
  for (std::size_t i = 0; i < out.rows.size(); ++i) {
    RowResult& row = out.rows[i];
    row.sums.clear();
    row.seconds = 0.0;
    for (const auto& shard : shards) row.seconds += shard.at("rows")[i].at("seconds").get<double>();
    for (const auto& [position, r, k] : scenes) {
      const auto& columns = shards[r].at("rows")[i].at("sums")[k];
      SceneSums sums;
      for (int c = 0; c < kNumColumns; ++c)
        sums[c] = {columns[c][0].get<double>(), columns[c][1].get<double>(), columns[c][2].get<long>()};
      row.sums.push_back(sums);
    }
  }
  return out;
}

}  // namespace imapsim::eval
