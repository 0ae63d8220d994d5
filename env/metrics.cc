#include "env/metrics.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "env/core/error.h"
#include "env/core/polyline.h"

namespace imapsim {

std::pair<double, double> displacement_errors(const Scenario& s, std::span<const EnvState> history, int index) {
  const Track& t = s.tracks[index];
  double sum = 0, last = kNotApplicable;
  int n = 0;
  for (std::size_t k = 1; k < history.size(); ++k) {
    const EnvState& st = history[k];
    if (!st.present[index] || !t.valid_at(st.step)) continue;
    last = (st.agents[index].position() - t.position_m[st.step]).norm();
    sum += last;
    ++n;
  }
  if (n == 0) return {kNotApplicable, kNotApplicable};
  return {sum / n, last};
}

LoggedPath::LoggedPath(const Track& t, int first) {
  for (int k = first; k < static_cast<int>(t.valid.size()); ++k) {
    if (!t.valid[k]) continue;
    if (!points_.empty() && (t.position_m[k] - points_.back()).norm() < 1e-3) continue;
    arc_.push_back(points_.empty() ? 0.0 : arc_.back() + (t.position_m[k] - points_.back()).norm());
    points_.push_back(t.position_m[k]);
    steps_.push_back(k);
  }
}

double LoggedPath::progress(Vec2 p, int& hint) const {
  if (empty()) return 0.0;
  // A window around the last answer keeps this O(1) per step and stops a looping route from
  // jumping to a far part of the path that passes nearby.
  const int segments = static_cast<int>(points_.size()) - 1;
  const int lo = std::max(0, hint - 10), hi = std::min(segments - 1, hint + 30);
  const PolylinePoint c = closest_on_polyline(points_, p, lo, hi);
  if (c.segment < 0 || hi < 0) return 0.0;
  hint = c.segment;
  const Vec2 d = points_[c.segment + 1] - points_[c.segment];
  return arc_[c.segment] + c.u * std::sqrt(d.dot(d));
}

double LoggedPath::length_until(int step) const {
  double len = 0;
  for (std::size_t i = 0; i < steps_.size() && steps_[i] <= step; ++i) len = arc_[i];
  return len;
}

EpisodeMetrics compute_metrics(const Scenario& s, std::span<const EnvState> history, const MetricsSelection& sel) {
  IMAPSIM_CHECK(!history.empty(), "metrics of an empty history");
  EpisodeMetrics m;
  m.scenario = s.name;
  m.steps = static_cast<int>(history.size()) - 1;
  m.tracks = static_cast<int>(s.tracks.size());
  m.others = static_cast<int>(sel.others.size());
  const EnvState& first = history.front();
  for (std::size_t i = 0; i < s.tracks.size(); ++i)
    if (sel.simulated[i] && first.present[i]) ++m.agents;

  if (sel.ego_index >= 0) std::tie(m.ade_ego, m.fde_ego) = displacement_errors(s, history, sel.ego_index);
  double ade = 0, fde = 0;
  int n = 0;
  for (int i : sel.others) {
    const auto [a, f] = displacement_errors(s, history, i);
    if (std::isnan(a)) continue;
    ade += a, fde += f, ++n;
  }
  if (n > 0) m.ade_others = ade / n, m.fde_others = fde / n;

  std::set<std::pair<int, int>> pairs;
  std::vector<std::uint8_t> collided(s.tracks.size(), 0), offroad(s.tracks.size(), 0);
  for (std::size_t k = 1; k < history.size(); ++k) {
    const EnvState& st = history[k];
    for (const auto& p : st.collision_pairs) pairs.insert(p), collided[p.first] = collided[p.second] = 1;
    for (std::size_t i = 0; i < s.tracks.size(); ++i) offroad[i] |= st.offroad[i];
  }
  m.collisions = static_cast<int>(pairs.size());
  for (const auto& [a, b] : pairs) {
    if (sel.simulated[a] || sel.simulated[b]) ++m.collisions_involving_simulated;
    auto ids = std::minmax(s.tracks[a].id, s.tracks[b].id);
    m.collision_pair_ids.emplace_back(ids.first, ids.second);
  }
  std::sort(m.collision_pair_ids.begin(), m.collision_pair_ids.end());
  int sim_collided = 0, sim_offroad = 0;
  for (std::size_t i = 0; i < s.tracks.size(); ++i) {
    if (!sel.simulated[i] || !first.present[i]) continue;
    sim_collided += collided[i];
    sim_offroad += offroad[i];
  }
  m.offroad = sim_offroad;
  m.offroad_defined = !s.road_graph.of_type(RoadType::kRoadEdge).empty();
  if (m.agents > 0) {
    m.collision_rate = static_cast<double>(sim_collided) / m.agents;
    if (m.offroad_defined) m.offroad_rate = static_cast<double>(sim_offroad) / m.agents;
  }
  if (sel.ego_index >= 0) {
    m.ego_collided = collided[sel.ego_index];
    m.ego_offroad = offroad[sel.ego_index];
    double min_d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 1; k < sel.ego_nearest_m.size(); ++k) min_d = std::min(min_d, sel.ego_nearest_m[k]);
    if (std::isfinite(min_d)) m.min_distance_ego_m = min_d;
    const Track& ego = s.tracks[sel.ego_index];
    LoggedPath path(ego, first.step);
    if (!path.empty()) {
      double progress = 0;
      int hint = 0;
      int last_present = first.step;
      for (std::size_t k = 1; k < history.size(); ++k)
        if (history[k].present[sel.ego_index]) {
          progress = path.progress(history[k].agents[sel.ego_index].position(), hint);
          last_present = history[k].step;
        }
      m.progress_ego_m = progress;
      const double logged = path.length_until(last_present);
      if (logged > 0.5) m.progress_ratio_ego = progress / logged;
    }
  }
  return m;
}

}  // namespace imapsim
