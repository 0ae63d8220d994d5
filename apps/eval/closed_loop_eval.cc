#include "apps/eval/closed_loop_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "agents/episode_runner.h"
#include "apps/eval/closed_loop_config.h"
#include "env/core/error.h"
#include "env/env.h"
#include "env/metrics.h"

namespace imapsim::apps::eval {

namespace {

ControllerSpec spec_of(const std::string& name, const ClosedLoopConfig& c) {
  ControllerSpec s;
  s.name = name;
  if (name == "imap") s.params = {{"model", c.model}};
  return s;
}

}  // namespace

ClosedLoopReport run_closed_loop(const std::vector<Scenario>& scenes, const ClosedLoopConfig& c) {
  if (c.controllers.empty()) IMAPSIM_FAIL("eval closed-loop: no controller given");
  for (const auto& name : c.controllers)
    if (name == "imap" && c.model.empty()) IMAPSIM_FAIL("eval closed-loop: the imap controller needs --model");
  ClosedLoopReport report;
  report.scenes_read = static_cast<int>(scenes.size());
  for (const auto& sc : scenes) report.scenes_used += sc.num_steps >= c.start_step + c.steps + 1 ? 1 : 0;
  for (const auto& name : c.controllers) {
    ClosedLoopRow row;
    row.controller = name;
    const auto t0 = std::chrono::steady_clock::now();
    double ade_sum = 0.0, fde_sum = 0.0;
    for (const auto& scene : scenes) {
      if (scene.num_steps < c.start_step + c.steps + 1) continue;
      Scenario sc = scene;
      if (sc.ego_index < 0) choose_ego(sc);
      const EnvConfig config =
          closed_loop_config("closed-loop", sc, c.start_step, c.steps, spec_of(name, c), {AgentType::kVehicle}, c.radius_m);
      Env env(config, std::move(sc));
      EpisodeRunner runner(env);
      const EpisodeResult r = runner.run(c.seed);
      const Scenario& s = env.scenario();
      const auto history = env.history();
      // Per controlled vehicle: collided / offroad at some step, displacement against the log.
      long vehicles = 0, collided = 0, offroad = 0, scored = 0, with_replayed = 0;
      double ade = 0.0, fde = 0.0;
      const int last = c.start_step + static_cast<int>(history.size()) - 1;
      for (int i = 0; i < static_cast<int>(s.tracks.size()); ++i) {
        if (runner.roles()[i] == kLogReplay || s.tracks[i].type != AgentType::kVehicle) continue;
        ++vehicles;
        // Events already there at the start (overlapping parked boxes, cars parked across a road
        // edge) are the data's, not the controller's: pairs overlapping at the first state and
        // agents offroad at the first state do not count.
        const EnvState& first = history.front();
        auto offroad_at = [&](const EnvState& st) { return i < static_cast<int>(st.offroad.size()) && st.offroad[i]; };
        bool hit = false, off = false, hit_replayed = false;
        for (const EnvState& st : history) {
          for (const auto& pair : st.collision_pairs) {
            if (pair.first != i && pair.second != i) continue;
            if (std::find(first.collision_pairs.begin(), first.collision_pairs.end(), pair) != first.collision_pairs.end())
              continue;
            hit = true;
            hit_replayed = hit_replayed || runner.roles()[pair.first == i ? pair.second : pair.first] == kLogReplay;
          }
          off = off || (offroad_at(st) && !offroad_at(first));
        }
        collided += hit, offroad += off, with_replayed += hit_replayed;
        if (!s.tracks[i].valid_at(c.start_step) || !s.tracks[i].valid_at(last)) continue;
        const auto [a, f] = displacement_errors(s, history, i);
        if (!std::isfinite(a) || !std::isfinite(f)) continue;
        ++scored, ade += a, fde += f;
      }
      ++row.scenes;
      row.vehicles += vehicles, row.collided += collided, row.offroad += offroad, row.scored += scored;
      row.collided_with_replayed += with_replayed;
      ade_sum += ade, fde_sum += fde;
      report.episodes.push_back({{"controller", name}, {"scene", s.name}, {"vehicles", vehicles},
                                 {"collided", collided}, {"collided_with_replayed", with_replayed},
                                 {"offroad", offroad}, {"scored", scored},
                                 {"ade_m", scored ? ade / scored : 0.0}, {"fde_m", scored ? fde / scored : 0.0},
                                 {"wall_s", r.wall_s}});
    }
    if (row.scored > 0) row.ade_m = ade_sum / row.scored, row.fde_m = fde_sum / row.scored;
    row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report.rows.push_back(row);
  }
  return report;
}

std::string format_closed_loop(const ClosedLoopReport& rep, const ClosedLoopConfig& c) {
  std::ostringstream o;
  o << "closed loop: " << rep.scenes_used << " of " << rep.scenes_read << " scenes have steps " << c.start_step
    << ".." << c.start_step + c.steps << "; the controller drives the ego and every vehicle within " << c.radius_m
    << " m, the rest replays the log; " << c.steps << " steps (" << c.steps / 10.0 << " s)\n";
  o << "  controller            scenes  vehicles  collision  (with replayed)  offroad   scored  ADE (m)  FDE (m)   wall s\n";
  for (const auto& r : rep.rows)
    o << "  " << std::left << std::setw(20) << r.controller << std::right << std::setw(8) << r.scenes << std::setw(10)
      << r.vehicles << std::fixed << std::setprecision(3) << std::setw(11) << r.collision_rate() << std::setw(17)
      << r.replayed_collision_rate() << std::setw(9)
      << r.offroad_rate() << std::setw(9) << r.scored << std::setprecision(2) << std::setw(9) << r.ade_m
      << std::setw(9) << r.fde_m << std::setprecision(1) << std::setw(9) << r.wall_s << "\n";
  return o.str();
}

nlohmann::json closed_loop_json(const ClosedLoopReport& rep, const ClosedLoopConfig& c) {
  nlohmann::json j;
  j["start_step"] = c.start_step, j["steps"] = c.steps, j["radius_m"] = c.radius_m, j["model"] = c.model;
  j["scenes_read"] = rep.scenes_read, j["scenes_used"] = rep.scenes_used;
  j["rows"] = nlohmann::json::array();
  for (const auto& r : rep.rows)
    j["rows"].push_back({{"controller", r.controller}, {"scenes", r.scenes}, {"vehicles", r.vehicles},
                         {"collision_rate", r.collision_rate()},
                         {"replayed_collision_rate", r.replayed_collision_rate()}, {"offroad_rate", r.offroad_rate()},
                         {"scored", r.scored}, {"ade_m", r.ade_m}, {"fde_m", r.fde_m}, {"wall_s", r.wall_s}});
  j["episodes"] = rep.episodes;
  return j;
}

}  // namespace imapsim::apps::eval
