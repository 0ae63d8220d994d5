// The legend and the traffic-light markers as OSMesa draws them: colours at the places
// render/legend.h and render/signal_marker.h say they go.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "render/legend.h"
#include "render/osmesa_renderer.h"
#include "render/signal_marker.h"
#include "render/style.h"
#include "tests/render/test_scenes.h"

namespace imapsim {
namespace {

using testing::one_agent_scene;

bool near(std::uint32_t p, Rgb want, int tolerance) {
  return std::abs(static_cast<int>((p >> 16) & 255) - want.r) <= tolerance &&
         std::abs(static_cast<int>((p >> 8) & 255) - want.g) <= tolerance &&
         std::abs(static_cast<int>(p & 255) - want.b) <= tolerance;
}

std::uint32_t at(const RgbImage& img, Vec2 px) {
  return img.pixel(static_cast<int>(std::floor(px.y)), static_cast<int>(std::floor(px.x)));
}

std::uint32_t packed(Rgb c) { return (std::uint32_t{c.r} << 16) | (std::uint32_t{c.g} << 8) | c.b; }

RenderOptions options(int w = 256, int h = 256) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.view_radius_m = 20.0;
  o.show_time = o.show_scale_bar = false;
  return o;
}

// Every state once, far enough apart not to touch, around an empty centre.
SceneDrawing lights_scene() {
  SceneDrawing s;
  s.ego_position_m = Vec2{0, 0};
  s.traffic_lights = {{1, {10, 0}, SignalState::kStop},          {2, {-10, 0}, SignalState::kCaution},
                      {3, {0, 10}, SignalState::kGo},            {4, {0, -10}, SignalState::kArrowGo},
                      {5, {10, 10}, SignalState::kFlashingStop}, {6, {-10, -10}, SignalState::kUnknown}};
  return s;
}

TEST(TrafficLightMarkers, EachStateHasItsColourAtTheStopPoint) {
  const SceneDrawing scene = lights_scene();
  RenderOptions o = options();
  o.show_legend = false;
  const RgbImage img = OsmesaRenderer(o).render(scene);
  const ViewTransform view = view_for(scene, o);
  for (const TrafficLightDrawing& l : scene.traffic_lights)
    EXPECT_TRUE(near(at(img, view.to_pixel(l.stop_point_m)), signal_style(l.state).colour, 3))
        << to_string(l.state) << ": " << std::hex << at(img, view.to_pixel(l.stop_point_m));
  // Without lights the same places are background: the colours above come from the markers.
  SceneDrawing none = scene;
  none.traffic_lights.clear();
  const RgbImage bare = OsmesaRenderer(o).render(none);
  for (const TrafficLightDrawing& l : scene.traffic_lights)
    EXPECT_EQ(at(bare, view.to_pixel(l.stop_point_m)), packed(kDefaultBackground));
}

TEST(TrafficLightMarkers, ArrowsAndFlashingLightsLookDifferentFromSteadyOnes) {
  SceneDrawing scene;
  scene.ego_position_m = Vec2{0, 0};
  scene.traffic_lights = {{1, {-8, 0}, SignalState::kGo}, {2, {0, 0}, SignalState::kArrowGo},
                          {3, {8, 0}, SignalState::kFlashingCaution}, {4, {8, 8}, SignalState::kCaution}};
  RenderOptions o = options(512, 512);  // markers of about 17 pixels: room to sample inside
  o.show_legend = false;
  const RgbImage img = OsmesaRenderer(o).render(scene);
  const ViewTransform view = view_for(scene, o);
  const double r = signal_marker_extent(view, o.width / 512.0);
  ASSERT_GT(r, 12.0);
  auto below = [&](int i, double f) { return view.to_pixel(scene.traffic_lights[i].stop_point_m) + Vec2{0, f * r}; };
  // An up-pointing triangle has no ink three quarters of the way down; a disc does.
  EXPECT_TRUE(near(at(img, below(0, 0.75)), kSignalGreen, 3)) << "steady green disc";
  EXPECT_TRUE(near(at(img, below(1, 0.75)), kDefaultBackground, 3)) << "green arrow is a triangle";
  EXPECT_TRUE(near(at(img, below(1, 0.0)), kSignalGreen, 3)) << "green arrow keeps the colour";
  // A flashing light has a gap between its body and its halo ring; a steady one does not.
  EXPECT_TRUE(near(at(img, below(2, 0.68)), kDefaultBackground, 3)) << "gap inside the flashing halo";
  EXPECT_TRUE(near(at(img, below(2, 0.9)), kSignalAmber, 20)) << "flashing halo ring";
  EXPECT_TRUE(near(at(img, below(3, 0.7)), kSignalAmber, 3)) << "steady amber disc";
}

TEST(TrafficLightMarkers, DifferentStatesAtOneStopPointSitSideBySide) {
  SceneDrawing scene;
  scene.ego_position_m = Vec2{0, 0};
  scene.traffic_lights = {{1, {0, 0}, SignalState::kStop}, {2, {0, 0}, SignalState::kArrowGo},
                          {3, {0, 0}, SignalState::kStop}};
  RenderOptions o = options();
  o.show_legend = false;
  const ViewTransform view = view_for(scene, o);
  const double r = signal_marker_extent(view, 0.5);
  const auto centres = signal_marker_centres(scene.traffic_lights, view, r);
  ASSERT_EQ(centres.size(), 3u);
  EXPECT_EQ(centres[0], centres[2]) << "equal states overlap";
  EXPECT_GT(centres[1].x - centres[0].x, 2 * r) << "a different state moves aside";
  const RgbImage img = OsmesaRenderer(o).render(scene);
  EXPECT_TRUE(near(at(img, centres[0]), kSignalRed, 3));
  EXPECT_TRUE(near(at(img, centres[1]), kSignalGreen, 3));
}

// The legend row whose label is `label`; fails the test when there is none.
const LegendRow* row_of(const LegendLayout& L, const std::string& label) {
  for (const LegendRow& r : L.rows)
    if (r.entry.label == label) return &r;
  ADD_FAILURE() << "no legend row '" << label << "'";
  return nullptr;
}

int dark_pixels(const RgbImage& img, const LegendRect& r) {
  int n = 0;
  for (int row = std::max(r.top, 0); row < std::min(r.bottom, img.height); ++row)
    for (int col = std::max(r.left, 0); col < std::min(r.right, img.width); ++col)
      n += ((img.pixel(row, col) >> 8) & 255) < 80;
  return n;
}

TEST(LegendRender, SwatchesHaveTheirColoursLabelsHaveInkAndOffRemovesIt) {
  SceneDrawing scene = one_agent_scene({0.0, 0.0}, 0.0, "idm");
  scene.agents[0].box = testing::make_box({0, 0}, 0.0, 4.5, 1.9);
  scene.traffic_lights = {{1, {0, -6}, SignalState::kStop}};
  scene.overlays.push_back({OverlayKind::kEgoPlan, {{0, 0}, {0, 8}}, std::nullopt});
  for (int size : {256, 1024}) {
    const RenderOptions o = options(size, size);
    const RgbImage img = OsmesaRenderer(o).render(scene);
    const LegendLayout L = layout_legend(legend_entries(scene, view_for(scene, o)), o.width, o.height);
    ASSERT_TRUE(L.visible);
    ASSERT_EQ(L.rows.size(), 3u) << "IDM, ego plan, red light";
    const LegendRow* idm = row_of(L, "IDM");
    const LegendRow* red = row_of(L, "red light");
    const LegendRow* plan = row_of(L, "ego plan");
    ASSERT_TRUE(idm && red && plan);
    EXPECT_TRUE(near(img.pixel(idm->swatch.centre_row(), idm->swatch.centre_col()), role_colour("idm"), 3)) << size;
    EXPECT_TRUE(near(img.pixel(red->swatch.centre_row(), red->swatch.centre_col()), kSignalRed, 3)) << size;
    // The plan's sample is a translucent ego-red line across the swatch.
    const std::uint32_t p = img.pixel(plan->swatch.centre_row(), plan->swatch.centre_col());
    EXPECT_GT(static_cast<int>((p >> 16) & 255) - static_cast<int>((p >> 8) & 255), 100) << size << std::hex << " " << p;
    const LegendRect label{idm->text_col, idm->text_row, L.box.right, idm->swatch.bottom};
    EXPECT_GT(dark_pixels(img, label), 10 * L.text_scale * L.text_scale) << "label text at " << size;

    RenderOptions off = o;
    off.show_legend = false;
    const RgbImage without = OsmesaRenderer(off).render(scene);
    EXPECT_EQ(dark_pixels(without, L.box), 0) << size;
    for (int row = L.box.top; row < L.box.bottom; ++row)
      for (int col = L.box.left; col < L.box.right; ++col)
        ASSERT_EQ(without.pixel(row, col), packed(kDefaultBackground)) << "legend off at " << size;
  }
}

TEST(LegendRender, BusySceneAndTinyFramesStayInsideWithoutCrashing) {
  SceneDrawing scene = testing::busy_scene();
  scene.traffic_lights = {{1, {5, 8}, SignalState::kGo}, {2, {9, 8}, SignalState::kFlashingCaution}};
  for (auto [w, h] : {std::pair{16, 16}, std::pair{64, 40}, std::pair{320, 90}, std::pair{1280, 720}}) {
    RenderOptions o = options(w, h);
    o.show_time = o.show_scale_bar = o.show_ids = true;
    const RgbImage img = OsmesaRenderer(o).render(scene);
    EXPECT_EQ(img.width, w);
    const LegendLayout L = layout_legend(legend_entries(scene, view_for(scene, o)), w, h);
    if (!L.visible) continue;
    EXPECT_GE(L.box.left, 0) << w << "x" << h;
    EXPECT_LE(L.box.right, w) << w << "x" << h;
    EXPECT_LE(L.box.bottom, h) << w << "x" << h;
  }
}

}  // namespace
}  // namespace imapsim
