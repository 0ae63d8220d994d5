#include "apps/eval/sim_agents_chart.h"

#include <limits>

#include "render/line_chart.h"

namespace imapsim::apps::eval::sim_agents {

namespace {
double value_or_nan(const nlohmann::json& v) {
  return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
}
}  // namespace

BarChart realism_chart(const SimAgentsReport& report, const nlohmann::json& table) {
  BarChart chart;
  chart.title = "Sim agents realism (WOSAC 2025), " + std::to_string(table["scenes_scored"].get<int>()) + " scenes";
  chart.y_label = "likelihood";
  chart.categories = {"meta-metric", "kinematic", "interactive", "map"};
  chart.y_min = 0.0, chart.y_max = 1.0;
  const char* keys[] = {"metametric", "kinematic", "interactive", "map_based"};
  for (std::size_t r = 0; r < report.rows.size(); ++r) {
    BarSeries s;
    s.label = report.rows[r].entry.label;
    s.colour = chart_colour(r);
    for (const char* k : keys) {
      const auto& m = table["rows"][r][k];
      s.value.push_back(value_or_nan(m["mean"]));
      s.lo.push_back(value_or_nan(m["lo"]));
      s.hi.push_back(value_or_nan(m["hi"]));
    }
    chart.series.push_back(std::move(s));
  }
  return chart;
}

void write_chart_png(const std::filesystem::path& path, const SimAgentsReport& report, const nlohmann::json& table,
                     bool force) {
  write_bar_chart_png(path, realism_chart(report, table), force);
}

}  // namespace imapsim::apps::eval::sim_agents
