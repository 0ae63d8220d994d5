// Real WOMD validation scenes with traffic lights, rendered as `imapsim render` would: each
// light in the frame shows its logged state at its stop point, and the legend names it.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "env/draw/scene_drawing.h"
#include "env/io/scenario_loader.h"
#include "render/legend.h"
#include "render/osmesa_renderer.h"
#include "render/png_io.h"
#include "render/signal_marker.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

bool near(std::uint32_t p, Rgb want, int tolerance) {
  return std::abs(static_cast<int>((p >> 16) & 255) - want.r) <= tolerance &&
         std::abs(static_cast<int>((p >> 8) & 255) - want.g) <= tolerance &&
         std::abs(static_cast<int>(p & 255) - want.b) <= tolerance;
}

struct Case {
  const char* file;
  int step;                         // -1: the file's current step
  std::vector<std::string> states;  // legend rows for lights this frame must have
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.file << " step " << c.step; }

class WomdLightsRender : public ::testing::TestWithParam<Case> {};

TEST_P(WomdLightsRender, LightsShowTheirLoggedStateAndTheLegendNamesThem) {
  const Case& c = GetParam();
  const Scenario s = load_scenario(testing::shared_data_dir() / "womd" / "val" / c.file);
  ASSERT_FALSE(s.traffic_lights.empty());
  const int step = c.step >= 0 ? c.step : s.current_step;
  const SceneDrawing scene = describe_log_step(s, step);
  ASSERT_EQ(scene.traffic_lights.size(), s.traffic_lights.size());

  RenderOptions o;
  o.width = o.height = 768;
  o.view_radius_m = 50.0;
  OsmesaRenderer renderer(o);
  const RgbImage img = renderer.render(scene);
  const std::filesystem::path png = testing::temp_dir() / "lights.png";
  write_png(png, img);

  const ViewTransform view = view_for(scene, o);
  const LegendLayout legend = layout_legend(legend_entries(scene, view), o.width, o.height);
  const auto centres = signal_marker_centres(scene.traffic_lights, view, signal_marker_extent(view, o.width / 512.0));
  int checked = 0;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const int col = static_cast<int>(std::floor(centres[i].x)), row = static_cast<int>(std::floor(centres[i].y));
    if (col < 0 || row < 0 || col >= o.width || row >= o.height || legend.box.contains(col, row)) continue;
    const SignalState state = scene.traffic_lights[i].state;
    EXPECT_EQ(state, step < static_cast<int>(s.traffic_lights[i].state.size()) ? s.traffic_lights[i].state[step]
                                                                               : SignalState::kUnknown);
    EXPECT_TRUE(near(img.pixel(row, col), signal_style(state).colour, 3))
        << "light of lane " << scene.traffic_lights[i].lane_id << " (" << to_string(state) << ") at (" << row << ", "
        << col << "): " << std::hex << img.pixel(row, col);
    ++checked;
  }
  EXPECT_GE(checked, 3) << "the ego's intersection is in the frame";
  for (const std::string& label : c.states) {
    bool found = false;
    for (const LegendRow& r : legend.rows)
      if (r.entry.label == label) {
        found = true;
        EXPECT_TRUE(near(img.pixel(r.swatch.centre_row(), r.swatch.centre_col()), r.entry.colour, 3)) << label;
      }
    EXPECT_TRUE(found) << "legend row '" << label << "'";
  }
  std::cout << c.file << " step " << step << ": " << checked << " lights checked, legend " << legend.rows.size()
            << " rows, " << png << "\n";
}

INSTANTIATE_TEST_SUITE_P(
    ValScenes, WomdLightsRender,
    ::testing::Values(Case{"tfrecord-00005-of-00150_2bd577a009790706.json.gz", -1,
                           {"red light", "red arrow", "unknown light"}},
                      Case{"tfrecord-00094-of-00150_48b0814dee9301a0.json.gz", 50, {"green light"}}));

}  // namespace
}  // namespace imapsim
