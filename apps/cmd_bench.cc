// `imapsim bench`: benchmarks that run whole episodes.
//
// `imapsim bench reactivity --data DIR --model PATH`: is a follower reactive to a leader that
// brakes hard? On real WOMD scenes (one file per scene in DIR, name order), at the start step it
// finds every vehicle (the follower) that drives behind another vehicle in the same lane: the
// nearest vehicle whose centre is 5..30 m ahead along the follower's heading and within 2 m
// laterally, heading difference < 0.3 rad, both faster than 1 m/s, the follower with a full
// second of history. Each pair runs one episode per follower type (imap, constant_velocity,
// log_replay, idm): the leader is replaced by an agent that brakes at --decel (4 m/s^2) to a stop
// along its logged path; the follower is the ego (so the scene is centred on it, as the IMAP
// policy was trained; `--centre leader` makes the braking leader the ego instead, as the planners
// see the vehicles behind the ego); every other agent log-replays. Collisions do not terminate anyone, so
// each episode runs its full length. Reported per follower type: the rear-end collision rate
// (the follower's box overlaps the leader's at some step), the minimum signed box distance
// between them up to the first contact (negative = penetration at that step), the follower's
// speed at the contact, and how often another agent hit the follower (log-replayed traffic
// behind it does not brake), as a table and optionally as JSON.
// The paired-leader probe (issue 11): each pair also runs 3 s with the leader accelerating at
// --accel (2 m/s^2) instead; the distance between the follower's positions after 3 s in the two
// episodes (median over pairs) says how much the follower's motion depends on its leader's.
// A follower that ignores the leader (constant velocity, log replay) scores 0.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "agents/imap/imap_controller.h"
#include "env/io/scenario_dir.h"
#include "agents/registry.h"
#include "apps/commands.h"
#include "agents/episode_runner.h"
#include "env/collision/collision_checker.h"
#include "env/core/error.h"
#include "env/env.h"
#include "env/step.h"
#include "render/output_path.h"

namespace imapsim::apps {

namespace {

struct Pair {
  int scene = 0;  // index in the loaded list
  int follower = 0, leader = 0;
  double gap_m = 0.0, lateral_m = 0.0, follower_speed = 0.0, leader_speed = 0.0;
};

struct Outcome {
  bool rear_end = false;
  int hit_step = -1;           // first step of overlap (log step)
  double min_distance_m = 0;   // minimum signed box distance follower-leader up to the first contact
  bool hit_by_other = false;   // the follower overlapped some other agent (log replay behind it, ...)
  double final_speed = 0;      // follower speed at the end
  double hit_speed = std::nan("");  // follower speed at the first contact
  Vec2 at_3s{std::nan(""), std::nan("")};  // follower position 30 steps after the start
  // --trace: per step from the start, the follower's speed and its signed box distance to the
  // leader (NaN, written null, where either is absent), to see how the follower approaches a stopping leader.
  std::vector<double> speed_mps, gap_m;
};

struct ProbeOptions {
  std::string data, model, json;
  std::string mode = "mean";
  std::string followers = "imap,constant_velocity,log_replay,idm";
  int scenes = 0;
  int start_step = 10;
  int steps = 80;
  double decel = 4.0;
  double accel = 2.0;  // the paired probe's accelerating leader
  double min_gap = 5.0, max_gap = 30.0, max_lateral = 2.0, max_heading = 0.3, min_speed = 1.0;
  int threads = 1;
  bool force = false;
  bool trace = false;
  // "follower": the episode is centred on the follower (the scenario's ego), as the policy was
  // trained. "leader": on the braking leader instead, with the follower one of the others, as the
  // planners' predictor sees the vehicles that react to the ego.
  std::string centre = "follower";
};

std::vector<Pair> find_pairs(const Scenario& sc, int scene_index, const ProbeOptions& o) {
  std::vector<Pair> out;
  const int t = o.start_step;
  auto moving_vehicle = [&](const Track& tr) {
    return tr.type == AgentType::kVehicle && tr.valid_at(t) && tr.velocity_mps[t].norm() > o.min_speed;
  };
  for (int f = 0; f < static_cast<int>(sc.tracks.size()); ++f) {
    const Track& tf = sc.tracks[f];
    if (!moving_vehicle(tf) || !tf.valid_over(t - 10, t)) continue;
    const Se2 frame = Se2::to_frame_of(tf.position_m[t], tf.heading_rad[t]);
    int best = -1;
    double best_dx = 1e300, best_dy = 0;
    for (int l = 0; l < static_cast<int>(sc.tracks.size()); ++l) {
      const Track& tl = sc.tracks[l];
      if (l == f || !moving_vehicle(tl)) continue;
      const Vec2 d = frame.apply(tl.position_m[t]);
      if (d.x < o.min_gap || d.x > o.max_gap || std::fabs(d.y) >= o.max_lateral) continue;
      if (std::fabs(wrap_angle(tl.heading_rad[t] - tf.heading_rad[t])) >= o.max_heading) continue;
      if (d.x < best_dx) best = l, best_dx = d.x, best_dy = d.y;
    }
    if (best < 0) continue;
    out.push_back({scene_index, f, best, best_dx, best_dy, tf.velocity_mps[t].norm(),
                   sc.tracks[best].velocity_mps[t].norm()});
  }
  return out;
}

ControllerSpec follower_spec(const std::string& type, const ProbeOptions& o) {
  ControllerSpec s;
  s.name = type;
  if (type == "imap") s.params = {{"model", o.model}, {"mode", o.mode}};
  return s;
}

// leader_accel > 0: the leader accelerates at that rate for 30 steps instead of braking.
Outcome run_pair(const Scenario& scene, const Pair& p, const std::string& follower_type, const ProbeOptions& o,
                 double leader_accel = 0.0) {
  Scenario sc = scene;
  const bool on_leader = o.centre == "leader";
  sc.ego_index = on_leader ? p.leader : p.follower;  // the episode (and the policy's frame) is centred on it
  EnvConfig c;
  c.name = "reactivity";
  c.scene = sc.source;
  c.start_step = o.start_step;
  c.episode_steps = leader_accel > 0 ? 30 : o.steps;
  c.agents.others.name = kLogReplay;
  c.agents.rest.name = kLogReplay;
  ControllerSpec brake;
  brake.name = "hard_brake";
  if (leader_accel > 0)
    brake.params["accel_mps2"] = leader_accel;
  else
    brake.params["decel_mps2"] = o.decel;
  if (on_leader) {
    c.agents.ego = brake;
    c.agents.overrides[sc.tracks[p.follower].id] = follower_spec(follower_type, o);
  } else {
    c.agents.ego = follower_spec(follower_type, o);
    c.agents.overrides[sc.tracks[p.leader].id] = brake;
  }
  c.termination.on_collision = false;
  Env env(c, std::move(sc));
  EpisodeRunner runner(env);
  Outcome out;
  out.min_distance_m = std::numeric_limits<double>::infinity();
  const Scenario& s = env.scenario();
  runner.run(0, -1, [&](Env& e) {
    const EnvState& st = e.state();
    if (st.present[p.follower] && st.step == o.start_step + 30) out.at_3s = st.agents[p.follower].position();
    if (!st.present[p.follower] || !st.present[p.leader]) {
      if (o.trace) out.speed_mps.push_back(std::nan("")), out.gap_m.push_back(std::nan(""));
      return;
    }
    const double gap = box_distance(agent_box(s, p.follower, st.agents[p.follower]),
                                    agent_box(s, p.leader, st.agents[p.leader]));
    if (o.trace) out.speed_mps.push_back(st.agents[p.follower].speed_mps), out.gap_m.push_back(gap);
    // Closest approach up to the first contact (after it the follower may drive through the
    // leader, as collisions do not terminate here).
    if (!out.rear_end) out.min_distance_m = std::min(out.min_distance_m, gap);
    for (const auto& [a, b] : st.collision_pairs) {
      const bool with_follower = a == p.follower || b == p.follower;
      const bool with_leader = a == p.leader || b == p.leader;
      if (with_follower && with_leader) {
        if (!out.rear_end) out.hit_step = st.step, out.hit_speed = st.agents[p.follower].speed_mps;
        out.rear_end = true;
      } else if (with_follower) {
        out.hit_by_other = true;
      }
    }
    out.final_speed = st.agents[p.follower].speed_mps;
  });
  return out;
}

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

// The finite entries (a follower that left the scene before 3 s has no position there).
std::vector<double> finite(const std::vector<double>& v) {
  std::vector<double> out;
  for (double x : v)
    if (std::isfinite(x)) out.push_back(x);
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int reactivity(const ProbeOptions& o) {
  if (!o.json.empty()) prepare_output_file(o.json, o.force);
  torch::set_num_threads(o.threads);
  imap::register_imap_controller();
  const auto types = split(o.followers);
  if (types.empty()) IMAPSIM_FAIL("--followers is empty");
  for (const auto& t : types)
    if (!is_known_controller(t)) IMAPSIM_FAIL("--followers: unknown controller '", t, "'");
  if (std::find(types.begin(), types.end(), "imap") != types.end()) {
    if (o.model.empty()) IMAPSIM_FAIL("--model is required when the followers include imap");
    imap::load_model_cached(o.model);  // fail before any episode
  }

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Scenario> scenes = load_scenario_dir(o.data, o.scenes);
  int with_future = 0;
  std::vector<Pair> pairs;
  for (int i = 0; i < static_cast<int>(scenes.size()); ++i) {
    Scenario& sc = scenes[i];
    if (sc.num_steps < o.start_step + o.steps + 1) continue;  // test-split files: no future
    ++with_future;
    if (sc.ego_index < 0) choose_ego(sc);
    const auto found = find_pairs(sc, i, o);
    pairs.insert(pairs.end(), found.begin(), found.end());
  }
  std::cout << "reactivity probe: " << scenes.size() << " scenes read from " << o.data << ", " << with_future
            << " with " << o.steps << " steps after step " << o.start_step << "; " << pairs.size()
            << " follower-leader pairs (leader " << o.min_gap << "-" << o.max_gap << " m ahead, lateral < "
            << o.max_lateral << " m, heading difference < " << o.max_heading << " rad, both faster than "
            << o.min_speed << " m/s) in " << [&] {
                 std::set<int> s;
                 for (const auto& p : pairs) s.insert(p.scene);
                 return s.size();
               }()
            << " scenes\n"
            << "leader brakes at " << o.decel << " m/s^2 to a stop; episode centred on the " << o.centre
            << "; others log-replay; " << o.steps
            << " steps; torch threads " << o.threads << "\n";
  if (pairs.empty()) IMAPSIM_FAIL(o.data, ": no follower-leader pair found");

  nlohmann::json j;
  j["data"] = o.data, j["model"] = o.model, j["mode"] = o.mode, j["decel_mps2"] = o.decel, j["centre"] = o.centre;
  j["start_step"] = o.start_step, j["steps"] = o.steps, j["scenes_read"] = scenes.size();
  j["scenes_with_future"] = with_future, j["pairs"] = pairs.size();
  j["selection"] = {{"min_gap_m", o.min_gap}, {"max_gap_m", o.max_gap}, {"max_lateral_m", o.max_lateral},
                    {"max_heading_rad", o.max_heading}, {"min_speed_mps", o.min_speed}};
  std::map<std::string, std::vector<Outcome>> results;
  std::map<std::string, std::vector<double>> displacement;  // paired probe, per pair
  for (const auto& type : types) {
    for (const auto& p : pairs) {
      results[type].push_back(run_pair(scenes[p.scene], p, type, o));
      const Outcome accel = run_pair(scenes[p.scene], p, type, o, o.accel);
      displacement[type].push_back((results[type].back().at_3s - accel.at_3s).norm());
    }
  }

  std::cout << "\n  follower             pairs  rear-end  rate    min gap (m): median   mean  p10    hit by others  "
               "speed at hit  final speed (m/s)  brake-vs-accel 3 s (m): median\n";
  nlohmann::json summary = nlohmann::json::object();
  for (const auto& type : types) {
    const auto& r = results[type];
    int hits = 0, others = 0;
    std::vector<double> gaps;
    double gap_sum = 0, final_speed = 0, hit_speed = 0;
    for (const auto& x : r) {
      hits += x.rear_end, others += x.hit_by_other;
      gaps.push_back(x.min_distance_m), gap_sum += x.min_distance_m, final_speed += x.final_speed;
      if (x.rear_end) hit_speed += x.hit_speed;
    }
    hit_speed = hits ? hit_speed / hits : std::nan("");
    std::vector<double> sorted = gaps;
    std::sort(sorted.begin(), sorted.end());
    const double p10 = sorted[static_cast<std::size_t>(0.1 * (sorted.size() - 1))];
    const double rate = static_cast<double>(hits) / r.size();
    std::cout << "  " << std::left << std::setw(20) << type << std::right << std::setw(6) << r.size() << std::setw(10)
              << hits << std::setw(7) << std::fixed << std::setprecision(3) << rate << std::setw(22)
              << std::setprecision(2) << median(gaps) << std::setw(7) << gap_sum / r.size() << std::setw(7) << p10
              << std::setw(15) << others << std::setw(14) << hit_speed << std::setw(19) << final_speed / r.size()
              << std::setw(18) << median(finite(displacement[type])) << "\n";
    summary[type] = {{"pairs", r.size()}, {"rear_end_collisions", hits}, {"rear_end_rate", rate},
                     {"min_gap_median_m", median(gaps)}, {"min_gap_mean_m", gap_sum / r.size()},
                     {"min_gap_p10_m", p10}, {"hit_by_others", others}, {"final_speed_mean_mps", final_speed / r.size()},
                     {"paired_displacement_median_m", median(finite(displacement[type]))}};
    if (hits) summary[type]["hit_speed_mean_mps"] = hit_speed;
  }
  j["summary"] = summary;
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Pair& p = pairs[k];
    const Scenario& sc = scenes[p.scene];
    nlohmann::json row = {{"scene", sc.name}, {"follower_id", sc.tracks[p.follower].id},
                          {"leader_id", sc.tracks[p.leader].id}, {"gap_m", p.gap_m}, {"lateral_m", p.lateral_m},
                          {"follower_speed_mps", p.follower_speed}, {"leader_speed_mps", p.leader_speed}};
    for (const auto& type : types) {
      const Outcome& x = results[type][k];
      row[type] = {{"rear_end", x.rear_end}, {"hit_step", x.hit_step}, {"min_gap_m", x.min_distance_m},
                   {"hit_by_others", x.hit_by_other}, {"final_speed_mps", x.final_speed},
                   {"paired_displacement_m", displacement[type][k]}};
      if (x.rear_end) row[type]["hit_speed_mps"] = x.hit_speed;
      if (o.trace) row[type]["trace"] = {{"speed_mps", x.speed_mps}, {"gap_m", x.gap_m}};
    }
    rows.push_back(row);
  }
  j["pair_results"] = rows;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  j["wall_s"] = wall;
  std::cout << "  wall time " << std::setprecision(1) << wall << " s\n";
  if (!o.json.empty()) {
    std::ofstream out(o.json);
    out << j.dump(1) << "\n";
    if (!out) IMAPSIM_FAIL(o.json, ": cannot write");
    std::cout << "json: " << o.json << "\n";
  }
  return 0;
}

}  // namespace

Handler register_bench(CLI::App& sub) {
  sub.require_subcommand(1);
  auto o = std::make_shared<ProbeOptions>();
  CLI::App* r = sub.add_subcommand(
      "reactivity", "Rear-end collision rate of followers (imap, constant velocity, log replay, idm) behind a leader that brakes hard");
  r->add_option("--data", o->data, "Folder of scenes (any format the loaders read), e.g. ../shared/data/womd/val")->required();
  r->add_option("--model", o->model, "IMAP model file for the imap follower");
  r->add_option("--scenes", o->scenes, "Read at most this many files (name order; 0: all)")->check(CLI::NonNegativeNumber);
  r->add_option("--json", o->json, "Write the summary and every pair's outcome as JSON");
  r->add_option("--followers", o->followers, "Comma-separated follower controllers (default imap,constant_velocity,log_replay,idm)");
  r->add_option("--mode", o->mode, "imap action mode: mean or sample")->check(CLI::IsMember({"mean", "sample"}));
  r->add_option("--decel", o->decel, "Leader deceleration in m/s^2 (default 4)")->check(CLI::PositiveNumber);
  r->add_option("--accel", o->accel, "Paired probe: the other leader's acceleration in m/s^2 (default 2)")
      ->check(CLI::PositiveNumber);
  r->add_option("--steps", o->steps, "Episode length in steps (default 80)")->check(CLI::PositiveNumber);
  r->add_option("--start-step", o->start_step, "Start step (default 10, WOMD's current step)")->check(CLI::Range(10, 89));
  r->add_option("--threads", o->threads, "Torch threads (default 1)")->check(CLI::PositiveNumber);
  r->add_flag("--force", o->force, "Overwrite the JSON file");
  r->add_option("--centre", o->centre,
                 "Centre each episode (the scenario's ego, the policy's frame) on the follower (default) or on the braking "
                 "leader, the follower then being one of the others, as the planners see the vehicles behind the ego")
      ->check(CLI::IsMember({"follower", "leader"}));
  r->add_flag("--trace", o->trace,
              "With --json: each pair's per-step follower speed and box distance to the leader (trace.speed_mps, "
              "trace.gap_m; null where either is absent)");
  return [o, r]() -> int {
    if (r->parsed()) return reactivity(*o);
    IMAPSIM_FAIL("unknown bench");
  };
}

}  // namespace imapsim::apps
