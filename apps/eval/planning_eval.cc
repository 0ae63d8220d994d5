#include "apps/eval/planning_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>

#include "agents/episode_runner.h"
#include "apps/eval/parallel.h"
#include "env/core/error.h"
#include "env/env.h"
#include "planners/planner_controller.h"
#include "planners/reference_path.h"

namespace imapsim::apps::eval {

namespace {

bool is_planner(const std::string& name) { return name == "ilf_mpc" || name == "ibr_mpc" || name == "mpc"; }

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return kNotApplicable;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return kNotApplicable;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

ControllerSpec world_spec(const std::string& world, const EnvConfig& env, const PlanningEvalConfig& c) {
  ControllerSpec s;
  if (world == "imap") {
    s.name = "imap";
    const auto& o = env.agents.others;
    const auto it = o.params.find("model");
    const bool from_yaml = o.name == "imap" && it != o.params.end();
    s.params["model"] = from_yaml ? it->second : ParamValue(c.world_model);
    if (from_yaml) s.base_dir = o.base_dir;  // the YAML's path resolves against its folder
  } else if (world == "idm") {
    s.name = "idm";
  } else if (world == "log") {
    s.name = kLogReplay;
  } else {
    IMAPSIM_FAIL("--worlds: unknown world '", world, "' (imap, idm, log)");
  }
  return s;
}

EpisodeOutcome run_episode(const PlanningEvalConfig& c, const std::string& yaml, const std::string& planner,
                           const std::string& world, std::uint64_t seed, bool control) {
  const auto t0 = std::chrono::steady_clock::now();
  EnvConfig env = EnvConfig::from_file(yaml);
  if (c.steps > 0) env.episode_steps = c.steps;
  ControllerSpec& ego = env.agents.ego;
  if (!is_planner(ego.name))
    IMAPSIM_FAIL(yaml, ": agents.ego must be a planner (ilf_mpc, ibr_mpc or mpc) whose params carry the task; it is '",
                 ego.name, "'");
  const auto [name, predictor] = planner_controller(planner);
  ego.name = name;
  ego.params.erase("predictor");
  if (!predictor.empty()) ego.params["predictor"] = predictor;
  for (const auto& [key, value] : c.ego_params) ego.params[key] = ParamValue::from_plain_scalar(value);
  if (control) ego.params["reward.adversarial_speed"] = 0.0;
  env.agents.others = world_spec(world, env, c);

  EpisodeOutcome out;
  out.scenario = env.name.empty() ? yaml : env.name;
  out.planner = planner, out.world = world, out.seed = seed, out.adversarial_control = control;

  Env e(load_scene_model(env));
  EpisodeRunner runner(e);
  runner.reset(seed);
  const int ego_index = e.ego_index();
  const AgentId ego_id = e.scenario().tracks[ego_index].id;
  const auto* ego_planner = dynamic_cast<const planners::PlannerController*>(runner.controller_of(ego_index));
  IMAPSIM_CHECK(ego_planner != nullptr, yaml, ": the ego is not driven by a planner controller");
  // The task as the controller resolved it at reset (its reference is the one it plans with).
  const planners::PlanningTask task = ego_planner->config().task;
  out.task = task.reference == planners::ReferenceKind::kLane    ? "lane_change"
             : task.reference == planners::ReferenceKind::kRoute ? "route"
                                                                  : "none";
  while (runner.step()) {
    const StepResult& r = runner.last_step();
    if (auto it = r.rewards.find(ego_id); it != r.rewards.end()) out.ego_return += it->second;
    if (auto it = r.infos.find(ego_id); it != r.infos.end()) {
      const auto& x = it->second.extra;
      if (auto p = x.find("planned"); p != x.end() && p->second > 0.5) {
        out.plan_times_s.push_back(x.at("plan_time_s"));
        out.iterations_to_1pct.push_back(x.at("iterations_to_1pct"));
      }
    }
  }
  out.reward_curves = ego_planner->reward_curves();

  const EpisodeMetrics m = e.metrics();
  const auto history = e.history();
  out.steps = m.steps;
  out.collided = m.ego_collided;
  out.offroad = m.ego_offroad;
  out.min_distance_m = m.min_distance_ego_m;
  if (out.task == "lane_change") {
    bool centred = false;
    for (const EnvState& s : history) {
      if (!s.present[ego_index]) continue;
      const AgentState& a = s.agents[ego_index];
      const double d = planners::distance_to(task.reference_m, a.position());
      const double dh = std::fabs(wrap_angle(a.heading_rad() - planners::heading_at(task.reference_m, a.position())));
      centred |= d <= c.lane_tolerance_m && dh <= c.heading_tolerance_rad;
    }
    out.success = centred && !out.collided;
  } else if (out.task == "route") {
    out.success = !out.collided && !out.offroad &&
                  (std::isnan(m.progress_ratio_ego) || m.progress_ratio_ego >= c.route_progress);
  }
  if (task.adversarial_target) {
    const int target = e.track_index(*task.adversarial_target);  // Error naming the id when absent
    std::vector<double> v;
    for (std::size_t k = 1; k < history.size(); ++k)
      if (history[k].present[target]) v.push_back(history[k].agents[target].speed_mps);
    if (!v.empty()) out.target_mean_speed_mps = mean(v);
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

// What the enumeration needs of a scenario: the name its episodes carry, and whether it has an
// adversarial target (then it also runs with the adversarial weight at 0).
struct ScenarioInfo {
  std::string name;
  bool adversarial = false;
};

ScenarioInfo scenario_info(const std::string& yaml) {
  const EnvConfig env = EnvConfig::from_file(yaml);
  return {env.name.empty() ? yaml : env.name, env.agents.ego.params.count("adversarial_target") > 0};
}

}  // namespace

std::pair<std::string, std::string> planner_controller(const std::string& key) {
  if (key == "ilf") return {"ilf_mpc", ""};
  if (key == "ibr") return {"ibr_mpc", ""};
  if (key == "cv") return {"mpc", "constant_velocity"};
  if (key == "log") return {"mpc", "log_replay"};
  if (key == "sampp_plan") return {"mpc", "sampp_plan"};
  IMAPSIM_FAIL("--planners: unknown planner '", key, "' (ilf, ibr, cv, log, sampp_plan)");
}

std::vector<EpisodeOutcome> run_planning_episodes(const PlanningEvalConfig& c,
                                                  const std::function<void(const std::string&)>& log) {
  return run_planning_episodes(c, {}, {}, log);
}

std::vector<EpisodeOutcome> run_planning_episodes(const PlanningEvalConfig& c,
                                                  const std::vector<EpisodeOutcome>& finished,
                                                  const std::function<void(const EpisodeOutcome&)>& on_episode,
                                                  const std::function<void(const std::string&)>& log) {
  if (c.scenarios.empty()) IMAPSIM_FAIL("eval planning: no scenario given");
  if (c.seeds < 1) IMAPSIM_FAIL("eval planning: --seeds must be >= 1, got ", c.seeds);
  if (c.jobs < 1) IMAPSIM_FAIL("eval planning: --jobs must be >= 1, got ", c.jobs);
  for (const auto& p : c.planners) planner_controller(p);  // unknown keys fail before any episode runs
  if (c.shard_count < 1 || c.shard_index < 0 || c.shard_index >= c.shard_count)
    IMAPSIM_FAIL("eval planning: shard ", c.shard_index, "/", c.shard_count, " is not a shard");
  struct Job {
    int index;
    std::string yaml, scenario, planner, world;
    std::uint64_t seed;
    bool control;
  };
  std::vector<Job> jobs;
  int index = 0;
  for (const auto& yaml : c.scenarios) {
    const ScenarioInfo info = scenario_info(yaml);
    const bool adversarial = c.adversarial_control && info.adversarial;
    for (const auto& world : c.worlds)
      for (const auto& planner : c.planners)
        for (int s = 0; s < c.seeds; ++s)
          for (int control = 0; control <= (adversarial ? 1 : 0); ++control) {
            if (index % c.shard_count == c.shard_index)
              jobs.push_back({index, yaml, info.name, planner, world, c.first_seed + static_cast<std::uint64_t>(s),
                              control != 0});
            ++index;
          }
  }
  // Episodes finished by an earlier run (a resumed journal) keep their outcomes; each must be
  // the episode its index names now, or the journal belongs to another enumeration.
  std::vector<EpisodeOutcome> out(jobs.size());
  std::vector<bool> have(jobs.size(), false);
  std::map<int, std::size_t> slot;  // episode index -> position in jobs
  for (std::size_t k = 0; k < jobs.size(); ++k) slot[jobs[k].index] = k;
  for (const EpisodeOutcome& f : finished) {
    const auto it = slot.find(f.index);
    if (it == slot.end()) IMAPSIM_FAIL("eval planning: finished episode ", f.index, " is not one of this run's episodes");
    const Job& j = jobs[it->second];
    if (f.scenario != j.scenario || f.planner != j.planner || f.world != j.world || f.seed != j.seed ||
        f.adversarial_control != j.control)
      IMAPSIM_FAIL("eval planning: finished episode ", f.index, " is ", f.scenario, " ", f.planner, " world=", f.world,
                   " seed=", f.seed, ", but this run's episode ", f.index, " is ", j.scenario, " ", j.planner,
                   " world=", j.world, " seed=", j.seed);
    if (have[it->second]) IMAPSIM_FAIL("eval planning: finished episode ", f.index, " is given twice");
    out[it->second] = f;
    have[it->second] = true;
  }
  std::vector<std::size_t> pending;
  for (std::size_t k = 0; k < jobs.size(); ++k)
    if (!have[k]) pending.push_back(k);
  if (log && pending.size() < jobs.size())
    log(std::to_string(jobs.size() - pending.size()) + " of " + std::to_string(jobs.size()) +
        " episodes already finished (resumed); running the other " + std::to_string(pending.size()));
  // Episodes are independent (each builds its own env, controllers and CEM generator), so they
  // run on `jobs` threads; the outcomes do not depend on the thread count (plan times do: the
  // threads share the cores).
  std::mutex mutex;  // the progress count, the journal and the log
  std::size_t done = 0;
  const std::size_t before = jobs.size() - pending.size();
  const auto t0 = std::chrono::steady_clock::now();
  run_jobs(c.jobs, pending.size(), [&](std::size_t p) {
    const std::size_t k = pending[p];
    const Job& j = jobs[k];
    EpisodeOutcome o = run_episode(c, j.yaml, j.planner, j.world, j.seed, j.control);
    o.index = j.index;
    std::lock_guard<std::mutex> lock(mutex);
    out[k] = o;
    ++done;
    if (on_episode) on_episode(o);
    if (!log) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::ostringstream line;
    line << std::fixed << "[" << before + done << "/" << jobs.size() << ", ETA " << std::setprecision(0)
         << elapsed / done * (pending.size() - done) << " s] " << std::setprecision(2) << o.scenario << " " << j.planner
         << " world=" << j.world << " seed=" << o.seed << (j.control ? " (adversarial weight 0)" : "") << ": "
         << (o.success ? "success" : "no success") << (o.collided ? ", collision" : "") << (o.offroad ? ", offroad" : "")
         << ", min dist " << o.min_distance_m << " m, " << o.plan_times_s.size() << " plans, median "
         << quantile(o.plan_times_s, 0.5) << " s";
    if (o.target_mean_speed_mps) line << ", target mean speed " << *o.target_mean_speed_mps << " m/s";
    line << " (" << o.wall_s << " s)";
    log(line.str());
  });
  return out;
}

nlohmann::json outcome_json(const EpisodeOutcome& o) {
  nlohmann::json j{{"index", o.index}, {"scenario", o.scenario}, {"planner", o.planner}, {"world", o.world},
                   {"task", o.task}, {"seed", o.seed}, {"adversarial_control", o.adversarial_control},
                   {"success", o.success}, {"collided", o.collided}, {"offroad", o.offroad},
                   {"min_distance_m", o.min_distance_m}, {"ego_return", o.ego_return}, {"steps", o.steps},
                   {"plan_times_s", o.plan_times_s}, {"iterations_to_1pct", o.iterations_to_1pct},
                   {"reward_curves", o.reward_curves}, {"wall_s", o.wall_s}};
  j["target_mean_speed_mps"] = o.target_mean_speed_mps ? nlohmann::json(*o.target_mean_speed_mps) : nlohmann::json(nullptr);
  return j;
}

EpisodeOutcome outcome_from_json(const nlohmann::json& j, const std::string& where) {
  EpisodeOutcome o;
  try {
    o.index = j.at("index").get<int>();
    o.scenario = j.at("scenario").get<std::string>(), o.planner = j.at("planner").get<std::string>();
    o.world = j.at("world").get<std::string>(), o.task = j.at("task").get<std::string>();
    o.seed = j.at("seed").get<std::uint64_t>(), o.adversarial_control = j.at("adversarial_control").get<bool>();
    o.success = j.at("success").get<bool>(), o.collided = j.at("collided").get<bool>();
    o.offroad = j.at("offroad").get<bool>();
    // NaN travels as null.
    auto number = [&](const char* key) {
      return j.at(key).is_null() ? std::numeric_limits<double>::quiet_NaN() : j.at(key).get<double>();
    };
    o.min_distance_m = number("min_distance_m"), o.ego_return = number("ego_return"), o.wall_s = number("wall_s");
    o.steps = j.at("steps").get<int>();
    for (const auto& v : j.at("plan_times_s")) o.plan_times_s.push_back(v.is_null() ? std::nan("") : v.get<double>());
    for (const auto& v : j.at("iterations_to_1pct"))
      o.iterations_to_1pct.push_back(v.is_null() ? std::nan("") : v.get<double>());
    for (const auto& curve : j.at("reward_curves")) {
      o.reward_curves.emplace_back();
      for (const auto& v : curve) o.reward_curves.back().push_back(v.is_null() ? std::nan("") : v.get<double>());
    }
    if (!j.at("target_mean_speed_mps").is_null()) o.target_mean_speed_mps = j.at("target_mean_speed_mps").get<double>();
  } catch (const nlohmann::json::exception& e) {
    IMAPSIM_FAIL(where, ": not a planning episode (", e.what(), ")");
  }
  return o;
}

std::vector<EpisodeOutcome> merge_outcomes(std::vector<std::vector<EpisodeOutcome>> shards) {
  std::vector<EpisodeOutcome> all;
  for (auto& s : shards) std::move(s.begin(), s.end(), std::back_inserter(all));
  std::sort(all.begin(), all.end(), [](const EpisodeOutcome& a, const EpisodeOutcome& b) { return a.index < b.index; });
  for (std::size_t k = 0; k < all.size(); ++k)
    if (all[k].index != static_cast<int>(k))
      IMAPSIM_FAIL("eval planning: the shards' episodes do not add up (episode ", k, " is ",
                   k > 0 && all[k].index == all[k - 1].index ? "repeated" : "missing", ")");
  return all;
}

std::vector<PlanningRow> summarise(const PlanningEvalConfig& c, const std::vector<EpisodeOutcome>& outcomes) {
  std::vector<PlanningRow> rows;
  for (const auto& planner : c.planners)
    for (const auto& world : c.worlds) {
      PlanningRow r;
      r.planner = planner, r.world = world;
      std::vector<double> dist, ret, times, iters, target, target_control;
      int success = 0, collided = 0, offroad = 0;
      for (const auto& o : outcomes) {
        if (o.planner != planner || o.world != world) continue;
        if (o.adversarial_control) {
          if (o.target_mean_speed_mps) target_control.push_back(*o.target_mean_speed_mps);
          continue;
        }
        ++r.episodes;
        success += o.success, collided += o.collided, offroad += o.offroad;
        if (!std::isnan(o.min_distance_m)) dist.push_back(o.min_distance_m);
        ret.push_back(o.ego_return);
        times.insert(times.end(), o.plan_times_s.begin(), o.plan_times_s.end());
        iters.insert(iters.end(), o.iterations_to_1pct.begin(), o.iterations_to_1pct.end());
        if (o.target_mean_speed_mps) target.push_back(*o.target_mean_speed_mps);
      }
      if (r.episodes == 0) continue;
      const double n = r.episodes;
      r.success_rate = success / n, r.collision_rate = collided / n, r.offroad_rate = offroad / n;
      r.min_distance_median_m = quantile(dist, 0.5);
      r.mean_return = mean(ret);
      r.plan_time_median_s = quantile(times, 0.5);
      r.plan_time_p95_s = quantile(times, 0.95);
      r.iterations_to_1pct_median = quantile(iters, 0.5);
      r.plans = static_cast<long>(times.size());
      r.target_speed_mps = mean(target);
      r.target_speed_control_mps = mean(target_control);
      rows.push_back(r);
    }
  return rows;
}

std::string format_planning_table(const std::vector<PlanningRow>& rows) {
  std::ostringstream s;
  s << std::left << std::setw(11) << "planner" << std::setw(6) << "world" << std::right << std::setw(5) << "eps"
    << std::setw(9) << "success" << std::setw(8) << "collide" << std::setw(8) << "offroad" << std::setw(10)
    << "min d(m)" << std::setw(9) << "return" << std::setw(14) << "plan s p50/95" << std::setw(9) << "iters1%";
  const bool adversarial = std::any_of(rows.begin(), rows.end(), [](const PlanningRow& r) {
    return !std::isnan(r.target_speed_mps);
  });
  if (adversarial) s << std::setw(20) << "target v adv/ctrl";
  s << "\n" << std::fixed;
  for (const auto& r : rows) {
    std::ostringstream t;
    t << std::fixed << std::setprecision(r.plan_time_median_s < 0.1 ? 3 : 2) << r.plan_time_median_s << "/"
      << r.plan_time_p95_s;
    s << std::left << std::setw(11) << r.planner << std::setw(6) << r.world << std::right << std::setw(5)
      << r.episodes << std::setprecision(2) << std::setw(9) << r.success_rate << std::setw(8) << r.collision_rate
      << std::setw(8) << r.offroad_rate << std::setw(10) << r.min_distance_median_m << std::setprecision(1)
      << std::setw(9) << r.mean_return << std::setw(14) << t.str() << std::setw(9) << r.iterations_to_1pct_median;
    if (adversarial) {
      std::ostringstream v;
      v << std::fixed << std::setprecision(2) << r.target_speed_mps << "/" << r.target_speed_control_mps;
      s << std::setw(20) << v.str();
    }
    s << "\n";
  }
  return s.str();
}

nlohmann::json success_rule_json(const PlanningEvalConfig& c) {
  return {{"lane_tolerance_m", c.lane_tolerance_m},
          {"heading_tolerance_rad", c.heading_tolerance_rad},
          {"route_progress", c.route_progress}};
}

nlohmann::json planning_json(const PlanningEvalConfig& c, const std::vector<PlanningRow>& rows,
                             const std::vector<EpisodeOutcome>& outcomes) {
  const auto num = [](double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
  nlohmann::json j;
  j["scenarios"] = c.scenarios;
  j["seeds"] = c.seeds;
  j["first_seed"] = c.first_seed;
  j["success_rule"] = success_rule_json(c);
  for (const auto& r : rows)
    j["rows"].push_back({{"planner", r.planner},
                         {"world", r.world},
                         {"episodes", r.episodes},
                         {"success_rate", r.success_rate},
                         {"collision_rate", r.collision_rate},
                         {"offroad_rate", r.offroad_rate},
                         {"min_distance_median_m", num(r.min_distance_median_m)},
                         {"mean_episode_reward", num(r.mean_return)},
                         {"plan_time_median_s", num(r.plan_time_median_s)},
                         {"plan_time_p95_s", num(r.plan_time_p95_s)},
                         {"iterations_to_1pct_median", num(r.iterations_to_1pct_median)},
                         {"plans", r.plans},
                         {"target_mean_speed_mps", num(r.target_speed_mps)},
                         {"target_mean_speed_control_mps", num(r.target_speed_control_mps)}});
  for (const auto& o : outcomes)
    j["episodes"].push_back({{"scenario", o.scenario},
                             {"planner", o.planner},
                             {"world", o.world},
                             {"seed", o.seed},
                             {"task", o.task},
                             {"adversarial_control", o.adversarial_control},
                             {"success", o.success},
                             {"collided", o.collided},
                             {"offroad", o.offroad},
                             {"min_distance_m", num(o.min_distance_m)},
                             {"episode_reward", o.ego_return},
                             {"steps", o.steps},
                             {"plans", o.plan_times_s.size()},
                             {"plan_time_median_s", num(quantile(o.plan_times_s, 0.5))},
                             {"target_mean_speed_mps", o.target_mean_speed_mps ? num(*o.target_mean_speed_mps)
                                                                               : nlohmann::json(nullptr)},
                             {"wall_s", o.wall_s}});
  return j;
}

}  // namespace imapsim::apps::eval
