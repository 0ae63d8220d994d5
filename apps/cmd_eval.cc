// `imapsim eval prediction`: the paper's ablation table (Table 1) on a split of recorded scenes.
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>

#include "env/io/scenario_dir.h"
#include "apps/commands.h"
#include "apps/distributed_options.h"
#include "apps/eval/prediction_eval.h"
#include "env/core/error.h"
#include "env/io/scenario_loader.h"
#include "render/output_path.h"

namespace imapsim::apps {

namespace {

namespace fs = std::filesystem;

struct PredictionOptions {
  std::string data;
  std::string models_dir = "models";
  std::vector<std::string> model_overrides;  // KEY=PATH
  std::vector<std::string> rows;
  std::string json;
  bool windows = false;
  bool force = false;
  int max_agents = 16;
  int batch_size = 32;
  int bootstrap = 1000;
  std::uint64_t seed = 0;
  int threads = 1;
  int max_files = 0;
  DistributedOptions dist;
};

// Any spec the loader registry reads: a folder of scenes in any mix of formats (read
// recursively, in path order), a file, a TFRecord with a selector, a zarr scene.
std::vector<Scenario> load_eval_scenes(const std::string& spec, int max_files) {
  LoadOptions options;
  options.max_scenes = max_files;
  return load_scenarios(spec, options);
}

int run_prediction(const PredictionOptions& o) {
  torch::set_num_threads(o.threads);
  std::map<std::string, std::string> files;
  for (const auto& row : eval::table_rows())
    if (!row.default_file.empty()) files[row.key] = (fs::path(o.models_dir) / row.default_file).string();
  for (const auto& kv : o.model_overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) IMAPSIM_FAIL("--model '", kv, "': expected KEY=PATH, e.g. map=models/imap_map.pt");
    const std::string key = kv.substr(0, eq);
    if (!files.count(key)) IMAPSIM_FAIL("--model '", kv, "': unknown row '", key, "'");
    files[key] = kv.substr(eq + 1);
  }
  std::set<std::string> wanted(o.rows.begin(), o.rows.end());
  for (const auto& w : wanted) {
    bool known = false;
    for (const auto& row : eval::table_rows()) known |= row.key == w;
    if (!known) IMAPSIM_FAIL("--rows: unknown row '", w, "'");
  }
  // Several ranks: rank R predicts the scenes R, R + N, ... of the loaded order and sends its
  // per-scene sums to rank 0, which puts them back in that order and prints the whole table.
  const learning::DistributedConfig dist = o.dist.config();
  std::unique_ptr<learning::ProcessGroup> group;
  if (dist.enabled()) {
    nlohmann::json fingerprint = {{"data", o.data}, {"rows", o.rows}, {"models", o.models_dir},
                                  {"model", o.model_overrides}, {"windows", o.windows}, {"max_agents", o.max_agents},
                                  {"max_files", o.max_files}};
    group = std::make_unique<learning::ProcessGroup>(dist, fingerprint.dump());
  }
  const bool root = !group || group->rank() == 0;
  if (root && !o.json.empty()) prepare_output_file(o.json, o.force);

  eval::PredictionEvalConfig config;
  config.window.max_agents = o.max_agents;
  config.all_windows = o.windows;
  config.batch_size = o.batch_size;
  config.bootstrap_resamples = o.bootstrap;
  config.seed = o.seed;
  std::cerr << "reading " << o.data << "\n";
  auto scenes = load_eval_scenes(o.data, o.max_files);
  std::map<std::string, int> load_order;  // scene name -> position in the loaded order
  for (std::size_t k = 0; k < scenes.size(); ++k)
    if (!load_order.emplace(scenes[k].name, static_cast<int>(k)).second && group)
      IMAPSIM_FAIL(o.data, ": two scenes are named ", scenes[k].name, "; ranks need unique names");
  if (group) {
    std::vector<Scenario> mine;
    for (std::size_t k = 0; k < scenes.size(); ++k)
      if (static_cast<int>(k % dist.world_size) == dist.rank) mine.push_back(std::move(scenes[k]));
    scenes = std::move(mine);
  }
  const auto data = eval::evaluation_windows(scenes, config);
  // Windows whose map is spread over every agent, for the models trained that way (built when
  // the first such row needs them).
  std::optional<learning::WindowDataset> agents_map_data;
  // (Only the map differs between the two sets: a model that reads none scores the same on both.)
  auto windows_for = [&](const learning::Predictor& p) -> const learning::WindowDataset& {
    const learning::WindowConfig* trained = p.trained_window();
    if (!p.uses_map() || !trained || trained->map_selection == learning::MapSelection::kCentre) return data;
    if (!agents_map_data) {
      eval::PredictionEvalConfig c = config;
      c.window.map_selection = learning::MapSelection::kAgents;
      agents_map_data.emplace(eval::evaluation_windows(scenes, c));
      IMAPSIM_CHECK(agents_map_data->size() == data.size(), "eval: the two window sets differ");
    }
    return *agents_map_data;
  };
  if (data.size() == 0)
    IMAPSIM_FAIL(o.data, group ? ": this rank's scenes have" : ": no scene has", " a 1 s history and a 3 s future to evaluate",
                 group ? " (use fewer ranks)" : "");

  eval::PredictionReport report;
  report.data = o.data;
  report.scenes = static_cast<int>(data.num_scenes());
  report.windows = static_cast<long>(data.size());
  report.all_windows = o.windows;
  report.bootstrap_resamples = o.bootstrap;
  report.data_has_map = false;
  for (std::size_t s = 0; s < data.num_scenes(); ++s) report.data_has_map |= !data.scene(s).road_graph.empty();

  for (const auto& spec : eval::table_rows()) {
    if (!wanted.empty() && !wanted.count(spec.key)) continue;
    eval::RowResult row;
    row.spec = spec;
    std::shared_ptr<learning::Predictor> predictor;
    if (spec.default_file.empty()) {
      predictor = eval::make_row_predictor(spec);
    } else {
      row.file = files.at(spec.key);
      if (!fs::exists(row.file)) {
        row.note = row.file + " not found";
        std::cerr << "warning: " << spec.label << ": " << row.note << "\n";
        report.rows.push_back(std::move(row));
        continue;
      }
      predictor = eval::make_row_predictor(spec, row.file);
    }
    if (predictor->uses_map() && !report.data_has_map) row.note = "no map input";
    std::cerr << "predicting " << spec.label << " ..." << std::flush;
    eval::evaluate_row(*predictor, windows_for(*predictor), config, row);
    row.available = true;
    std::cerr << " " << row.seconds << " s\n";
    report.rows.push_back(std::move(row));
  }
  if (group) {
    const auto parts = group->gather_at_root("prediction", eval::shard_json(report, data).dump());
    if (!root) {
      std::cerr << "rank " << group->rank() << ": " << report.scenes << " scenes sent to rank 0\n";
      return 0;
    }
    std::vector<nlohmann::json> shards;
    for (const auto& part : parts) shards.push_back(nlohmann::json::parse(part));
    report = eval::merge_shards(report, shards, load_order);
  }
  const eval::SceneBootstrap boot(report.scenes, o.bootstrap, o.seed);
  std::cout << eval::format_report(report, boot);
  if (!o.json.empty()) {
    std::ofstream out(o.json);
    out << eval::report_json(report, boot).dump(2) << "\n";
    if (!out) IMAPSIM_FAIL(o.json, ": cannot write");
  }
  return 0;
}

}  // namespace

Handler register_eval(CLI::App& sub) {
  sub.require_subcommand(1);
  auto* pred = sub.add_subcommand(
      "prediction", "Ablation table: ADE/FDE at 3 s of the ego and of other agents for each predictor");
  auto o = std::make_shared<PredictionOptions>();
  pred->add_option("--data", o->data, "Folder of scenes (*.json, *.json.gz) or any scene file the loaders read")
      ->required();
  pred->add_option("--models", o->models_dir, "Folder of the model files (sampp.pt, imap_map.pt, ...)");
  pred->add_option("--model", o->model_overrides, "Use this file for a row: KEY=PATH (keys: see --rows)");
  pred->add_option("--rows", o->rows, "Rows to evaluate (default all): cv sampp sampp_plan no_interact interact map map_nlls")
      ->delimiter(',');
  pred->add_option("--json", o->json, "Also write the table as JSON to this file");
  pred->add_flag("--windows", o->windows, "Every start step 10..60 with a full 3 s future (default: step 10 only)");
  pred->add_flag("--force", o->force, "Overwrite an existing --json file");
  pred->add_option("--max-agents", o->max_agents, "Agents per window: the ego and the nearest within 50 m (16: as in training)")
      ->check(CLI::PositiveNumber);
  pred->add_option("--batch-size", o->batch_size, "Windows per forward pass")->check(CLI::PositiveNumber);
  pred->add_option("--bootstrap", o->bootstrap, "Bootstrap resamples over scenes")->check(CLI::PositiveNumber);
  pred->add_option("--seed", o->seed, "Seed of the bootstrap draws");
  pred->add_option("--threads", o->threads, "Torch threads")->check(CLI::PositiveNumber);
  pred->add_option("--max-files", o->max_files, "Read at most this many scenes (0: all)");
  add_distributed_options(pred, o->dist);
  Handler planning = add_eval_planning(sub);
  Handler closed_loop = add_eval_closed_loop(sub);
  Handler sim_agents = add_eval_sim_agents(sub);
  Handler merge = add_eval_merge(sub);
  return [o, pred, planning, closed_loop, sim_agents, merge]() -> int {
    if (pred->parsed()) return run_prediction(*o);
    for (const Handler* h : {&planning, &closed_loop, &sim_agents, &merge})
      if (const int rc = (*h)(); rc >= 0) return rc;
    IMAPSIM_FAIL("eval: name a subcommand (prediction, planning, closed-loop, sim-agents, merge)");
  };
}

}  // namespace imapsim::apps
