#include "apps/eval/prediction_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "learning/torch_unicycle.h"
#include "env/core/error.h"

namespace imapsim::eval {

const char* column_name(Column c) {
  switch (c) {
    case kEgo: return "ego";
    case kOthers: return "others";
    case kMoving: return "others_moving";
    case kEgoMoving: return "ego_moving";
    case kMovingOnLane: return "others_moving_on_lane";
    case kMovingOffLane: return "others_moving_off_lane";
    case kPedestrians: return "pedestrians";
    case kNumColumns: break;
  }
  return "?";
}

void accumulate_errors(const learning::SceneTensors& scene, const torch::Tensor& pred, int current,
                       std::span<const int> scene_of_row, const SelectionConfig& selection,
                       std::vector<SceneSums>& sums, std::span<const std::uint8_t> on_lane) {
  const auto& st = scene.states;
  IMAPSIM_CHECK(st.dim() == 4 && pred.dim() == 4 && pred.size(-1) == 2, "prediction shape ", pred.sizes(),
                " for states ", st.sizes());
  const long b = st.size(0), a = st.size(1), t = st.size(2), horizon = pred.size(2);
  IMAPSIM_CHECK(pred.size(0) == b && pred.size(1) == a, "prediction shape ", pred.sizes(), " for states ",
                st.sizes());
  IMAPSIM_CHECK(current + horizon == t - 1, "window of ", t, " steps does not end ", horizon,
                " steps after the current step ", current);
  IMAPSIM_CHECK(static_cast<long>(scene_of_row.size()) == b, "scene_of_row has ", scene_of_row.size(),
                " rows for a batch of ", b);
  IMAPSIM_CHECK(on_lane.empty() || static_cast<long>(on_lane.size()) == b * a, "on_lane has ", on_lane.size(),
                " entries for ", b, " x ", a, " agents");
  auto attr = scene.attr.to(torch::kFloat64).contiguous();
  const double* At = attr.data_ptr<double>();
  auto states = st.to(torch::kFloat64).contiguous();
  auto valid = scene.valid.to(torch::kFloat64).contiguous();
  auto p = pred.to(torch::kFloat64).contiguous();
  const double* S = states.data_ptr<double>();
  const double* V = valid.data_ptr<double>();
  const double* P = p.data_ptr<double>();
  for (long bi = 0; bi < b; ++bi) {
    const int si = scene_of_row[bi];
    IMAPSIM_CHECK(si >= 0 && si < static_cast<int>(sums.size()), "scene index ", si, " out of range");
    for (long ai = 0; ai < a; ++ai) {
      const double* v = V + (bi * a + ai) * t;
      auto valid_over = [&](long from, long to) {
        for (long k = from; k <= to; ++k)
          if (v[k] < 0.5) return false;
        return true;
      };
      Column col;
      if (ai == 0) {
        if (v[current] < 0.5 || !valid_over(current + 1, t - 1)) continue;
        col = kEgo;
      } else {
        if (!valid_over(0, t - 1)) continue;
        col = kOthers;
      }
      const double* s = S + (bi * a + ai) * t * learning::kStateDim;
      const double* q = P + (bi * a + ai) * horizon * 2;
      double ade = 0.0, fde = 0.0;
      for (long k = 0; k < horizon; ++k) {
        const double* g = s + (current + 1 + k) * learning::kStateDim;
        const double dx = q[2 * k] - g[learning::kX], dy = q[2 * k + 1] - g[learning::kY];
        const double e = std::sqrt(dx * dx + dy * dy);
        if (!std::isfinite(e))
          IMAPSIM_FAIL("non-finite prediction for window row ", bi, ", agent ", ai, " at step ", k + 1);
        ade += e;
        if (k == horizon - 1) fde = e;
      }
      ColumnSums one{ade / static_cast<double>(horizon), fde, 1};
      sums[si][col].add(one);
      const bool moving = s[current * learning::kStateDim + learning::kSpeed] > selection.moving_speed_mps;
      if (col == kEgo) {
        if (moving) sums[si][kEgoMoving].add(one);
        continue;
      }
      const double* type_one_hot = At + (bi * a + ai) * learning::kAgentAttrDim + 2;
      if (type_one_hot[static_cast<int>(AgentType::kPedestrian)] > 0.5) sums[si][kPedestrians].add(one);
      if (!moving) continue;
      sums[si][kMoving].add(one);
      if (!on_lane.empty()) sums[si][on_lane[bi * a + ai] ? kMovingOnLane : kMovingOffLane].add(one);
    }
  }
}

bool ends_on_lane(const Scenario& scenario, int track, int step, const SelectionConfig& selection) {
  if (track < 0 || track >= static_cast<int>(scenario.tracks.size())) return false;
  const Track& tr = scenario.tracks[track];
  if (!tr.valid_at(step)) return false;
  const auto hit = scenario.road_graph.nearest(tr.position_m[step], RoadType::kLane);
  return hit && hit->distance_m <= selection.lane_coverage_m;
}

ColumnMean column_mean(std::span<const SceneSums> sums, Column c) {
  ColumnSums total;
  for (const auto& s : sums) total.add(s[c]);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (total.count == 0) return {nan, nan, 0};
  return {total.ade / total.count, total.fde / total.count, total.count};
}

SceneBootstrap::SceneBootstrap(int num_scenes, int resamples, std::uint64_t seed) {
  IMAPSIM_CHECK(num_scenes >= 1 && resamples >= 1, "bootstrap over ", num_scenes, " scenes with ", resamples,
                " resamples");
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, num_scenes - 1);
  draws_.assign(resamples, std::vector<int>(num_scenes, 0));
  for (auto& d : draws_)
    for (int i = 0; i < num_scenes; ++i) ++d[pick(rng)];
}

std::vector<double> SceneBootstrap::resampled_means(std::span<const SceneSums> sums, Column c, bool fde) const {
  std::vector<double> out;
  out.reserve(draws_.size());
  for (const auto& d : draws_) {
    IMAPSIM_CHECK(d.size() == sums.size(), "bootstrap built for ", d.size(), " scenes, given ", sums.size());
    double total = 0.0;
    long n = 0;
    for (std::size_t s = 0; s < d.size(); ++s) {
      total += d[s] * (fde ? sums[s][c].fde : sums[s][c].ade);
      n += d[s] * sums[s][c].count;
    }
    out.push_back(n > 0 ? total / n : std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

namespace {
Interval percentile_interval(std::vector<double> v, double level) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (v.empty()) return {nan, nan};
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const double pos = q * (v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const auto hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - lo) * (v[hi] - v[lo]);
  };
  const double tail = (1.0 - level) / 2.0;
  return {at(tail), at(1.0 - tail)};
}
}  // namespace

Interval SceneBootstrap::interval(std::span<const SceneSums> sums, Column c, bool fde, double level) const {
  return percentile_interval(resampled_means(sums, c, fde), level);
}

Interval SceneBootstrap::paired_difference(std::span<const SceneSums> a, std::span<const SceneSums> b, Column c,
                                           bool fde, double level) const {
  auto ma = resampled_means(a, c, fde), mb = resampled_means(b, c, fde);
  for (std::size_t i = 0; i < ma.size(); ++i) ma[i] -= mb[i];
  return percentile_interval(std::move(ma), level);
}

}  // namespace imapsim::eval
