// `imapsim eval closed-loop --data DIR`: 8 s of real traffic driven by each controller
// (apps/eval/closed_loop_eval.h), collision and offroad rates and ADE/FDE against the log.
#include <torch/torch.h>

#include <fstream>
#include <iostream>

#include "env/io/scenario_dir.h"
#include "apps/commands.h"
#include "apps/eval/closed_loop_eval.h"
#include "env/core/error.h"
#include "render/output_path.h"

namespace imapsim::apps {

namespace {
struct ClosedLoopOptions {
  eval::ClosedLoopConfig config;
  std::string data, json;
  int max_files = 0, threads = 1;
  bool force = false;
};
}  // namespace

Handler add_eval_closed_loop(CLI::App& eval) {
  auto o = std::make_shared<ClosedLoopOptions>();
  auto* cmd = eval.add_subcommand(
      "closed-loop", "8 s closed loop: each controller drives every vehicle within 50 m; collision, offroad, ADE/FDE");
  cmd->add_option("--data", o->data, "Folder of scenes or a scene file the loaders read")->required();
  cmd->add_option("--model", o->config.model, "IMAP model file for the imap controller");
  cmd->add_option("--controllers", o->config.controllers, "Controllers to compare (default imap,idm,constant_velocity)")
      ->delimiter(',');
  cmd->add_option("--steps", o->config.steps, "Episode length in steps (default 80: 8 s)")->check(CLI::PositiveNumber);
  cmd->add_option("--start-step", o->config.start_step, "Start step (default 10)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--radius", o->config.radius_m, "Controlled vehicles within this many metres of the ego (50)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-files", o->max_files, "Read at most this many scenes (0: all)");
  cmd->add_option("--threads", o->threads, "Torch threads")->check(CLI::PositiveNumber);
  cmd->add_option("--json", o->json, "Also write the table and every episode as JSON");
  cmd->add_flag("--force", o->force, "Overwrite an existing --json file");
  return [o, cmd]() -> int {
    if (!cmd->parsed()) return -1;
    if (!o->json.empty()) prepare_output_file(o->json, o->force);
    torch::set_num_threads(o->threads);
    const auto scenes = load_scenario_dir(o->data, o->max_files);
    const auto report = eval::run_closed_loop(scenes, o->config);
    std::cout << eval::format_closed_loop(report, o->config);
    if (!o->json.empty()) {
      std::ofstream out(o->json);
      out << eval::closed_loop_json(report, o->config).dump(1) << "\n";
      if (!out) IMAPSIM_FAIL(o->json, ": cannot write");
    }
    return 0;
  };
}

}  // namespace imapsim::apps
