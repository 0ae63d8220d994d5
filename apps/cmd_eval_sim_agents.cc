// `imapsim eval sim-agents --data DIR`: the Waymo Sim Agents realism meta-metric of each controller
// in closed loop (apps/eval/sim_agents_eval.h); `imapsim eval merge` joins shards of it.
#include <torch/torch.h>

#include <fstream>
#include <iostream>
#include <thread>

#include "apps/commands.h"
#include "apps/distributed_options.h"
#include "apps/eval/sim_agents_chart.h"
#include "apps/eval/sim_agents_eval.h"
#include "env/core/error.h"
#include "env/io/scenario_loader.h"
#include "render/output_path.h"

namespace imapsim::apps {

namespace {

namespace sa = eval::sim_agents;

struct TableOutputs {
  std::string json, png;
  bool force = false;
  sa::TableOptions table;
};

struct SimAgentsOptions {
  std::string data, model = "models/imap_map.pt", shard = "0/1";
  std::vector<std::string> controllers{"log_replay", "constant_velocity", "idm", "imap"};
  sa::SimAgentsConfig config;
  int max_files = 0;
  TableOutputs out;
  DistributedOptions dist;
};

struct MergeOptions {
  std::vector<std::string> inputs;
  TableOutputs out;
};

void add_table_options(CLI::App* cmd, TableOutputs& o) {
  cmd->add_option("--json", o.json, "Write the per-scene scores and the table as JSON (eval merge reads it)");
  cmd->add_option("--png", o.png, "Write a bar chart of the meta-metric and its three groups per controller");
  cmd->add_flag("--force", o.force, "Overwrite existing --json / --png files");
  cmd->add_option("--bootstrap", o.table.resamples, "Bootstrap resamples over scenes (default 1000)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o.table.seed, "Seed of the bootstrap draws (default 0)");
  cmd->add_option("--compare-to", o.table.compare_to,
                  "Rows to take paired meta-metric differences against (default: constant_velocity, idm)")
      ->delimiter(',');
}

void write_outputs(const sa::SimAgentsReport& report, const TableOutputs& o) {
  // The bootstrap runs once; the text, the JSON and the chart show the same numbers.
  const nlohmann::json table = sa::table_json(report, o.table);
  std::cout << sa::format_table(report, table);
  if (!o.json.empty()) {
    nlohmann::json j = sa::report_json(report);
    j["table"] = table;
    std::ofstream f(o.json);
    f << j.dump(1) << "\n";
    if (!f) IMAPSIM_FAIL(o.json, ": cannot write");
    std::cerr << "wrote " << o.json << "\n";
  }
  if (!o.png.empty()) {
    sa::write_chart_png(o.png, report, table, true);
    std::cerr << "wrote " << o.png << "\n";
  }
}

void prepare_outputs(const TableOutputs& o) {
  if (!o.json.empty()) prepare_output_file(o.json, o.force);
  if (!o.png.empty()) prepare_output_file(o.png, o.force);
}

// "I/N" -> (I, N).
std::pair<int, int> parse_shard(const std::string& s) {
  const auto slash = s.find('/');
  try {
    if (slash != std::string::npos) {
      std::size_t a = 0, b = 0;
      const int i = std::stoi(s.substr(0, slash), &a), n = std::stoi(s.substr(slash + 1), &b);
      if (a == slash && b == s.size() - slash - 1 && n >= 1 && i >= 0 && i < n) return {i, n};
    }
  } catch (const std::exception&) {
  }
  IMAPSIM_FAIL("--shard '", s, "': expected I/N with 0 <= I < N, e.g. 0/4");
}

}  // namespace

Handler add_eval_sim_agents(CLI::App& eval) {
  auto o = std::make_shared<SimAgentsOptions>();
  o->config.threads = std::max(1u, std::thread::hardware_concurrency());
  auto* cmd = eval.add_subcommand(
      "sim-agents", "Waymo Sim Agents realism meta-metric (2025 configuration) of each controller in closed loop");
  cmd->add_option("--data", o->data, "Folder of scenes or a scene file the loaders read")->required();
  cmd->add_option("--controllers", o->controllers,
                  "Rows: registered controllers (log_replay, constant_velocity, idm, imap, ...), imap_sample "
                  "(sampled actions), imap=PATH / imap_sample=PATH for a model file")
      ->delimiter(',');
  cmd->add_option("--model", o->model, "Model file of the imap rows that name none (default models/imap_map.pt)");
  cmd->add_option("--rollouts", o->config.rollouts, "Rollouts per scene (default 32; deterministic controllers run once)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--steps", o->config.steps, "Simulated steps (default 80: 8 s)")->check(CLI::PositiveNumber);
  cmd->add_option("--start-step", o->config.start_step, "Step the simulation starts from (default 10)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", o->config.threads, "Scenes simulated in parallel (default: the machine's cores)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--shard", o->shard, "Run slice I of N of the scenes (sorted by name), e.g. 0/4; join with eval merge");
  cmd->add_option("--max-files", o->max_files, "Read at most this many scenes (0: all)");
  add_table_options(cmd, o->out);
  add_distributed_options(cmd, o->dist);
  return [o, cmd]() -> int {
    if (!cmd->parsed()) return -1;
    std::tie(o->config.shard_index, o->config.shard_count) = parse_shard(o->shard);
    o->config.controllers = sa::parse_controllers(o->controllers, o->model);
    // Several ranks: rank R runs shard R of the world size and sends its report to rank 0,
    // which merges them into the table one process would print.
    const learning::DistributedConfig dist = o->dist.config();
    std::unique_ptr<learning::ProcessGroup> group;
    if (dist.enabled()) {
      if (o->config.shard_count != 1) IMAPSIM_FAIL("--shard and --world-size both split the scenes; give one");
      nlohmann::json fingerprint = {{"data", o->data}, {"controllers", o->controllers}, {"model", o->model},
                                    {"rollouts", o->config.rollouts}, {"steps", o->config.steps},
                                    {"start_step", o->config.start_step}, {"max_files", o->max_files}};
      group = std::make_unique<learning::ProcessGroup>(dist, fingerprint.dump());
      o->config.shard_index = dist.rank, o->config.shard_count = dist.world_size;
    }
    if (!group || group->rank() == 0) prepare_outputs(o->out);
    // Parallelism is over scenes; each controller's tensor work stays on its own thread.
    torch::set_num_threads(1);
    LoadOptions load;
    load.max_scenes = o->max_files;
    std::cerr << "reading " << o->data << "\n";
    const auto scenes = load_scenarios(o->data, load);
    const auto report = sa::run_sim_agents(scenes, o->config);
    if (!group) {
      write_outputs(report, o->out);
      return 0;
    }
    const auto parts = group->gather_at_root("sim-agents", sa::report_json(report).dump());
    if (group->rank() != 0) {
      std::cerr << "rank " << group->rank() << ": " << report.notes.size() << " scenes sent to rank 0\n";
      return 0;
    }
    std::vector<sa::SimAgentsReport> reports;
    for (std::size_t r = 0; r < parts.size(); ++r)
      reports.push_back(sa::report_from_json(nlohmann::json::parse(parts[r]), "rank " + std::to_string(r)));
    write_outputs(sa::merge_reports(reports), o->out);
    return 0;
  };
}

Handler add_eval_merge(CLI::App& eval) {
  auto o = std::make_shared<MergeOptions>();
  auto* cmd = eval.add_subcommand("merge", "Join the --json files of eval sim-agents shards into one table");
  cmd->add_option("inputs", o->inputs, "The shards' JSON files")->required()->check(CLI::ExistingFile);
  add_table_options(cmd, o->out);
  return [o, cmd]() -> int {
    if (!cmd->parsed()) return -1;
    prepare_outputs(o->out);
    std::vector<sa::SimAgentsReport> parts;
    for (const auto& path : o->inputs) {
      std::ifstream f(path);
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(f);
      } catch (const nlohmann::json::exception& e) {
        IMAPSIM_FAIL(path, ": not valid JSON (", e.what(), ")");
      }
      parts.push_back(sa::report_from_json(j, path));
    }
    write_outputs(sa::merge_reports(parts), o->out);
    return 0;
  };
}

}  // namespace imapsim::apps
