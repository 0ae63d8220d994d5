#pragma once
// `imapsim eval prediction`: every row of the table predicts the same evaluation windows, the
// errors are summed per scene, and intervals are bootstrapped over scenes with the same draws
// for every row (so that the paired intervals between rows are meaningful).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "learning/dataset.h"
#include "apps/eval/prediction_metrics.h"
#include "apps/eval/predictors.h"

namespace imapsim::eval {

struct PredictionEvalConfig {
  learning::WindowConfig window;  // max_agents: the ego and the nearest others within 50 m
  bool all_windows = false;   // false: start step 10 only; true: every start step 10..60
  int batch_size = 32;
  SelectionConfig selection;
  int bootstrap_resamples = 1000;
  std::uint64_t seed = 0;     // of the bootstrap draws
};

struct RowResult {
  RowSpec spec;
  std::string file;           // model file ("" for CV)
  bool available = false;     // false: the model file is missing (row printed as n/a)
  std::string note;           // why not available, or "no map input" on map-less data
  std::vector<SceneSums> sums;  // per scene of the dataset
  double seconds = 0.0;       // wall time of the row's predictions
};

struct PredictionReport {
  std::string data;
  int scenes = 0;
  long windows = 0;
  bool data_has_map = true;
  bool all_windows = false;
  int bootstrap_resamples = 0;
  std::vector<RowResult> rows;
};

// The evaluation windows of `scenes` under `config` (start step 10, or 10..60).
learning::WindowDataset evaluation_windows(std::vector<Scenario> scenes, const PredictionEvalConfig& config);

// Runs `predictor` on every window of `data` and fills row.sums (one entry per scene).
void evaluate_row(learning::Predictor& predictor, const learning::WindowDataset& data, const PredictionEvalConfig& config,
                  RowResult& row);

// The table as text: means, 95% intervals of the others columns, and paired intervals of each
// available row against the available row above it.
std::string format_report(const PredictionReport& report, const SceneBootstrap& bootstrap);

// {"rows": [{"model", "ade_ego", "fde_ego", "ade_others", "fde_others", "ade_others_moving",
// "fde_others_moving", counts, intervals, ...}], ...}; unavailable rows carry nulls.
nlohmann::json report_json(const PredictionReport& report, const SceneBootstrap& bootstrap);

// A rank's part of a distributed table (its rows' per-scene sums, with the scenes' names) and the
// whole table from every rank's part: scenes in `load_order` (name -> position in the loaded
// order, which the one-process table follows). `like` gives everything but the sums.
nlohmann::json shard_json(const PredictionReport& report, const learning::WindowDataset& data);
PredictionReport merge_shards(const PredictionReport& like, const std::vector<nlohmann::json>& shards,
                              const std::map<std::string, int>& load_order);

}  // namespace imapsim::eval
