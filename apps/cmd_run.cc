// `imapsim run SCENARIO`: one episode of a scenario YAML or a WOMD data file, metrics table.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "apps/commands.h"
#include "apps/episode_runner.h"
#include "apps/metrics_report.h"
#include "apps/output_guard.h"
#include "env/core/error.h"
#include "env/env.h"

namespace imapsim::apps {

namespace {

struct RunOptions {
  std::string scenario;
  std::uint64_t seed = 0;
  bool seed_given = false;
  int steps = -1;
  std::string metrics_json;
  bool force = false;
  bool quiet = false;
};

bool is_yaml(const std::string& path) {
  const auto ext = std::filesystem::path(path).extension().string();
  return ext == ".yaml" || ext == ".yml";
}

int run(const RunOptions& o) {
  EnvConfig config = is_yaml(o.scenario) ? EnvConfig::from_file(o.scenario) : EnvConfig::for_data_file(o.scenario);
  if (o.steps > 0) config.episode_steps = o.steps;
  if (!o.metrics_json.empty()) check_output_path(o.metrics_json, o.force);
  Env env(config);
  EpisodeRunner runner(env);
  const std::uint64_t seed = o.seed_given ? o.seed : config.seed;
  ProgressBar progress("episode", config.episode_steps);
  const EpisodeResult result = runner.run(seed, -1, [&](const Env& e) {
    progress.update(static_cast<int>(e.history().size()) - 1);
  });
  progress.finish();
  if (!o.quiet) {
    print_metrics_table(std::cout, result.metrics);
    std::cout << "  " << "wall time (s)" << std::string(21, ' ') << result.wall_s << "\n";
  }
  if (!o.metrics_json.empty()) {
    std::ofstream out(o.metrics_json);
    out << metrics_json(result.metrics) << "\n";
    if (!out) IMAPSIM_FAIL(o.metrics_json, ": cannot write");
  }
  return 0;
}

}  // namespace

Handler register_run(CLI::App& sub) {
  auto o = std::make_shared<RunOptions>();
  sub.add_option("scenario", o->scenario, "Scenario YAML (scenarios/*.yaml) or WOMD data file (all agents log-replay)")
      ->required();
  sub.add_option("--seed", o->seed, "Episode seed (default: the scenario's)")->each([o](const std::string&) { o->seed_given = true; });
  sub.add_option("--steps", o->steps, "Episode length in steps (default: the scenario's)")->check(CLI::PositiveNumber);
  sub.add_option("--metrics-json", o->metrics_json, "Write the metrics as JSON to this file");
  sub.add_flag("--force", o->force, "Overwrite existing output files");
  sub.add_flag("--quiet", o->quiet, "Do not print the metrics table");
  return [o] { return run(*o); };
}

}  // namespace imapsim::apps
