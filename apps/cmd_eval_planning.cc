// `imapsim eval planning SCENARIOS...`: the planner benchmark table (apps/eval/planning_eval.h)
// and the convergence figure (reward per CEM iteration, ILF-MPC vs IBR-MPC).
#include <torch/torch.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "apps/distributed_options.h"
#include "apps/eval/planning_eval.h"
#include "apps/eval/planning_journal.h"
#include "env/core/error.h"
#include "render/line_chart.h"
#include "render/output_path.h"

namespace imapsim::apps {

namespace {

struct PlanningOptions {
  eval::PlanningEvalConfig config;
  std::string json, convergence_png, episodes;
  bool force = false, resume = false;
  int threads = 1;
  std::vector<std::string> sets;  // KEY=VALUE
  DistributedOptions dist;
};

// Mean over plans of the gap to the plan's final value, in % of |final|, per iteration: the
// plans' rewards differ in scale from step to step, their relative convergence does not.
std::vector<double> relative_gap_curve(const std::vector<eval::EpisodeOutcome>& outcomes, const std::string& planner) {
  std::vector<double> sum;
  std::vector<int> count;
  for (const auto& o : outcomes) {
    if (o.planner != planner || o.adversarial_control) continue;
    for (const auto& curve : o.reward_curves) {
      if (curve.empty() || curve.back() == 0.0) continue;
      if (sum.size() < curve.size()) sum.resize(curve.size(), 0.0), count.resize(curve.size(), 0);
      for (std::size_t i = 0; i < curve.size(); ++i) {
        sum[i] += 100.0 * (curve.back() - curve[i]) / std::fabs(curve.back());
        ++count[i];
      }
    }
  }
  for (std::size_t i = 0; i < sum.size(); ++i) sum[i] /= count[i];
  return sum;
}

void write_convergence(const PlanningOptions& o, const std::vector<eval::EpisodeOutcome>& outcomes) {
  LineChart chart;
  // Capitals: the project's 5x7 font has only a few lower-case glyphs.
  chart.title = "CEM CONVERGENCE: GAP TO THE FINAL PLAN REWARD";
  chart.x_label = "ITERATION (ILF: CEM ITERATION, IBR: BEST-RESPONSE ITERATION)";
  chart.y_label = "GAP TO FINAL REWARD (% OF FINAL), MEAN OVER PLANS";
  const std::pair<const char*, Rgb> styles[] = {{"ilf", {214, 39, 40}}, {"ibr", {31, 119, 180}}};
  for (const auto& [key, colour] : styles) {
    const auto y = relative_gap_curve(outcomes, key);
    if (y.empty()) continue;
    ChartSeries s;
    s.label = key == std::string("ilf") ? "ILF-MPC" : "IBR-MPC";
    s.colour = colour;
    for (std::size_t i = 0; i < y.size(); ++i) s.x.push_back(static_cast<double>(i + 1)), s.y.push_back(y[i]);
    chart.series.push_back(std::move(s));
  }
  if (chart.series.empty()) IMAPSIM_FAIL("--convergence-png needs the ilf or ibr planner in --planners");
  write_line_chart_png(o.convergence_png, chart, true);
}

int run_planning(PlanningOptions& o) {
  torch::set_num_threads(o.threads);
  for (const auto& kv : o.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) IMAPSIM_FAIL("--set '", kv, "': expected KEY=VALUE, e.g. samples=32");
    o.config.ego_params[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  // Several ranks: rank R runs the episodes R, R + N, ... and sends them to rank 0, which prints
  // the table one process would.
  const learning::DistributedConfig dist = o.dist.config();
  std::unique_ptr<learning::ProcessGroup> group;
  if (o.resume && o.episodes.empty()) IMAPSIM_FAIL("--resume needs --episodes FILE (the journal to continue)");
  if (dist.enabled() && !o.episodes.empty())
    IMAPSIM_FAIL("--episodes: one journal per process is not supported; run several ranks without it, or one "
                 "process with --jobs N");
  if (dist.enabled()) {
    // The journal's fingerprint: ranks with other settings, success rule or model files refuse to start.
    group = std::make_unique<learning::ProcessGroup>(dist, eval::planning_fingerprint(o.config).dump());
    o.config.shard_index = dist.rank, o.config.shard_count = dist.world_size;
  }
  const bool root = !group || group->rank() == 0;
  if (root && !o.json.empty()) prepare_output_file(o.json, o.force);
  if (root && !o.convergence_png.empty()) prepare_output_file(o.convergence_png, o.force);
  std::unique_ptr<eval::PlanningJournal> journal;
  if (!o.episodes.empty())
    journal = std::make_unique<eval::PlanningJournal>(o.episodes, eval::planning_fingerprint(o.config), o.resume,
                                                      o.force);
  auto outcomes = eval::run_planning_episodes(
      o.config, journal ? journal->finished() : std::vector<eval::EpisodeOutcome>{},
      [&](const eval::EpisodeOutcome& e) {
        if (journal) journal->append(e);
      },
      [](const std::string& line) { std::cerr << line << "\n"; });
  if (group) {
    nlohmann::json mine = nlohmann::json::array();
    for (const auto& e : outcomes) mine.push_back(eval::outcome_json(e));
    const auto parts = group->gather_at_root("planning", mine.dump());
    if (!root) {
      std::cerr << "rank " << group->rank() << ": " << outcomes.size() << " episodes sent to rank 0\n";
      return 0;
    }
    std::vector<std::vector<eval::EpisodeOutcome>> shards;
    for (std::size_t r = 0; r < parts.size(); ++r) {
      shards.emplace_back();
      for (const auto& e : nlohmann::json::parse(parts[r]))
        shards.back().push_back(eval::outcome_from_json(e, "rank " + std::to_string(r)));
    }
    outcomes = eval::merge_outcomes(std::move(shards));
  }
  const auto rows = eval::summarise(o.config, outcomes);
  std::cout << eval::format_planning_table(rows);
  if (!o.json.empty()) {
    std::ofstream out(o.json);
    out << eval::planning_json(o.config, rows, outcomes).dump(2) << "\n";
    if (!out) IMAPSIM_FAIL(o.json, ": cannot write");
  }
  if (!o.convergence_png.empty()) {
    write_convergence(o, outcomes);
    std::cout << "convergence figure: " << o.convergence_png << "\n";
  }
  return 0;
}

}  // namespace

std::function<int()> add_eval_planning(CLI::App& eval) {
  auto* sub = eval.add_subcommand("planning", "Planner benchmark: closed-loop episodes per planner and world");
  auto o = std::make_shared<PlanningOptions>();
  auto& c = o->config;
  add_distributed_options(sub, o->dist);
  sub->add_option("scenarios", c.scenarios, "Scenario YAMLs whose ego is a planner (its params carry the task)")
      ->required();
  sub->add_option("--planners", c.planners, "Planners: ilf ibr cv log sampp_plan (default all)")->delimiter(',');
  sub->add_option("--worlds", c.worlds, "What drives the others: imap idm log (default all)")->delimiter(',');
  sub->add_option("--seeds", c.seeds, "Seeds per (scenario, planner, world)")->check(CLI::PositiveNumber);
  sub->add_option("--first-seed", c.first_seed, "First episode seed");
  sub->add_option("--steps", c.steps, "Episode length override (steps)")->check(CLI::PositiveNumber);
  sub->add_option("--world-model", c.world_model, "IMAP model of the imap world when a YAML names none");
  sub->add_option("--set", o->sets, "Ego planner parameter for every scenario, KEY=VALUE (e.g. replan_every=5)");
  sub->add_option("--json", o->json, "Also write rows and episodes as JSON to this file");
  sub->add_option("--convergence-png", o->convergence_png, "Write the reward-per-iteration figure (ILF vs IBR)");
  sub->add_option("--episodes", o->episodes,
                  "Append every finished episode to this JSON Lines journal (flushed at once), for --resume");
  sub->add_flag("--resume", o->resume,
                "Continue the run whose --episodes journal this is: only the episodes it lacks are run");
  sub->add_flag("--force", o->force, "Overwrite existing output files");
  sub->add_option("--threads", o->threads, "Torch threads")->check(CLI::PositiveNumber);
  sub->add_option("--jobs", c.jobs, "Episodes run at once on threads (default 1; plan times then share the cores)")
      ->check(CLI::PositiveNumber);
  return [o, sub]() -> int { return sub->parsed() ? run_planning(*o) : -1; };
}

}  // namespace imapsim::apps
