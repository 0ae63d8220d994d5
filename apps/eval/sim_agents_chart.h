#pragma once
// The bar chart of `imapsim eval sim-agents --png`: per controller, the meta-metric and its three
// groups (kinematic, interactive, map) with their 95% bootstrap intervals as error bars.
#include <filesystem>

#include "apps/eval/sim_agents_eval.h"
#include "render/bar_chart.h"

namespace imapsim::apps::eval::sim_agents {

// `table`: what table_json computed for `report`.
BarChart realism_chart(const SimAgentsReport& report, const nlohmann::json& table);
void write_chart_png(const std::filesystem::path& path, const SimAgentsReport& report, const nlohmann::json& table,
                     bool force);

}  // namespace imapsim::apps::eval::sim_agents
