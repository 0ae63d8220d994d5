#include "apps/metrics_report.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>

namespace imapsim::apps {

namespace {

std::string fmt(double v, int digits = 3) {
  if (std::isnan(v)) return "n/a";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

void print_metrics_table(std::ostream& out, const EpisodeMetrics& m) {
  const auto row = [&](const std::string& name, const std::string& value) {
    out << "  " << std::left << std::setw(34) << name << std::right << std::setw(12) << value << "\n";
  };
  out << "Episode metrics: " << m.scenario << "\n";
  row("steps", std::to_string(m.steps));
  row("simulated agents / tracks", std::to_string(m.agents) + " / " + std::to_string(m.tracks));
  row("ADE ego (m)", fmt(m.ade_ego));
  row("FDE ego (m)", fmt(m.fde_ego));
  row("ADE others (m), n=" + std::to_string(m.others), fmt(m.ade_others));
  row("FDE others (m)", fmt(m.fde_others));
  row("collisions (pairs, any agent)", std::to_string(m.collisions));
  row("collisions involving simulated", std::to_string(m.collisions_involving_simulated));
  row("collision rate (simulated)", fmt(m.collision_rate));
  row("offroad (simulated agents)", m.offroad_defined ? std::to_string(m.offroad) : "n/a (no road edges)");
  row("offroad rate (simulated)", fmt(m.offroad_rate));
  row("ego collided / offroad", std::string(m.ego_collided ? "yes" : "no") + " / " +
                                    (!m.offroad_defined ? "n/a" : m.ego_offroad ? "yes" : "no"));
  row("min distance ego-others (m)", fmt(m.min_distance_ego_m));
  row("ego progress (m)", fmt(m.progress_ego_m, 1));
  row("ego progress / logged", fmt(m.progress_ratio_ego));
}

std::string metrics_json(const EpisodeMetrics& m, int indent) {
  nlohmann::json j;
  j["scenario"] = m.scenario;
  j["steps"] = m.steps;
  j["agents"] = m.agents;
  j["tracks"] = m.tracks;
  j["others"] = m.others;
  j["ade_ego"] = num(m.ade_ego);
  j["fde_ego"] = num(m.fde_ego);
  j["ade_others"] = num(m.ade_others);
  j["fde_others"] = num(m.fde_others);
  j["collisions"] = m.collisions;
  j["collisions_involving_simulated"] = m.collisions_involving_simulated;
  j["collision_rate"] = num(m.collision_rate);
  j["offroad"] = m.offroad_defined ? nlohmann::json(m.offroad) : nlohmann::json(nullptr);
  j["offroad_defined"] = m.offroad_defined;
  j["offroad_rate"] = num(m.offroad_rate);
  j["ego_collided"] = m.ego_collided;
  j["ego_offroad"] = m.ego_offroad;
  j["min_distance_ego_m"] = num(m.min_distance_ego_m);
  j["progress_ego_m"] = num(m.progress_ego_m);
  j["progress_ratio_ego"] = num(m.progress_ratio_ego);
  j["collision_pairs"] = nlohmann::json::array();
  for (const auto& [a, b] : m.collision_pair_ids) j["collision_pairs"].push_back({a, b});
  return j.dump(indent);
}

}  // namespace imapsim::apps
