#pragma once
// Scoring single-mode predictions the way the paper's Table 1 does (and the issue spells out):
//   ego     = agent 0 of an un-augmented window (the SDC, or choose_ego's pick), scored when it
//             is valid over the whole future;
//   others  = every other agent of the window valid over the whole 1 s history and 3 s future
//             (window agents are those valid at the current step within 50 m of the ego);
//   moving  = others faster than 1 m/s at the current step.
// Per-group columns (issue 11) split these further: the ego when it moves (> 1 m/s at the
// current step), moving others whose logged 3 s end point lies within 2 m of a lane centre line
// of the scene ("on the lane map") or not, and the other agents that are pedestrians.
// ADE = mean over the horizon of the position error, FDE = the error at the last step; a column
// is the mean over its (agent, window) pairs. Sums are kept per scene so that intervals can be
// bootstrapped over scenes (windows of one scene are not independent).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "learning/scene_tensors.h"
#include "env/scenario.h"

namespace imapsim::eval {

struct ColumnSums {
  double ade = 0.0, fde = 0.0;
  long count = 0;
  void add(const ColumnSums& o) { ade += o.ade, fde += o.fde, count += o.count; }
};

enum Column : int {
  kEgo = 0, kOthers = 1, kMoving = 2,
  kEgoMoving = 3, kMovingOnLane = 4, kMovingOffLane = 5, kPedestrians = 6,
  kNumColumns = 7
};
const char* column_name(Column c);

using SceneSums = std::array<ColumnSums, kNumColumns>;

struct SelectionConfig {
  double moving_speed_mps = 1.0;
  double lane_coverage_m = 2.0;  // an end point this close to a lane centre line is on the map
};

// Adds the errors of `pred` ([B, A, horizon, 2], window frame) against the logged future of
// `scene` (T = current + 1 + horizon steps) to sums[scene_of_row[b]]. Throws Error on shape
// mismatches or a non-finite prediction of a scored agent (naming the row and agent).
// on_lane[b * A + a] != 0 marks agents whose end point is on the lane map (lane_coverage); empty:
// the on/off-lane columns stay empty.
void accumulate_errors(const learning::SceneTensors& scene, const torch::Tensor& pred, int current,
                       std::span<const int> scene_of_row, const SelectionConfig& selection,
                       std::vector<SceneSums>& sums, std::span<const std::uint8_t> on_lane = {});

// Whether the logged position of track `track` at `step` is within selection.lane_coverage_m of a
// lane centre line of `scenario` (false when the scene has no lanes or the track is absent).
bool ends_on_lane(const Scenario& scenario, int track, int step, const SelectionConfig& selection);

// Mean of a column over all scenes (NaN when nothing was scored).
struct ColumnMean {
  double ade = 0.0, fde = 0.0;
  long count = 0;
};
ColumnMean column_mean(std::span<const SceneSums> sums, Column c);

// 95% (or `level`) percentile-bootstrap intervals over scenes, from `resamples` draws of a
// seeded generator. The same draws are used for every model, which makes paired intervals of
// differences meaningful.
struct Interval {
  double lo = 0.0, hi = 0.0;
};
class SceneBootstrap {
 public:
  SceneBootstrap(int num_scenes, int resamples, std::uint64_t seed);
  int resamples() const { return static_cast<int>(draws_.size()); }
  // Interval of a column's ADE (fde = false) or FDE mean.
  Interval interval(std::span<const SceneSums> sums, Column c, bool fde, double level = 0.95) const;
  // Interval of mean(a) - mean(b) over the same resampled scenes.
  Interval paired_difference(std::span<const SceneSums> a, std::span<const SceneSums> b, Column c,
                             bool fde, double level = 0.95) const;

 private:
  std::vector<double> resampled_means(std::span<const SceneSums> sums, Column c, bool fde) const;
  // draws_[r][s]: how many times scene s is drawn in resample r.
  std::vector<std::vector<int>> draws_;
};

}  // namespace imapsim::eval
