#include "render/osmesa_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "env/core/error.h"
#include "render/style.h"
#include "tests/render/test_scenes.h"

namespace imapsim {
namespace {

using testing::busy_scene;
using testing::one_agent_scene;

// llvmpipe drifts by a few levels across hosts (DESIGN.md section 8): compare per channel.
void expect_colour(const RgbImage& img, Vec2 pixel, Rgb want, int tolerance, const char* what) {
  const int col = static_cast<int>(std::floor(pixel.x)), row = static_cast<int>(std::floor(pixel.y));
  const std::uint32_t p = img.pixel(row, col);
  const int r = (p >> 16) & 255, g = (p >> 8) & 255, b = p & 255;
  EXPECT_LE(std::abs(r - want.r), tolerance) << what << " at (row " << row << ", col " << col << ")";
  EXPECT_LE(std::abs(g - want.g), tolerance) << what << " at (row " << row << ", col " << col << ")";
  EXPECT_LE(std::abs(b - want.b), tolerance) << what << " at (row " << row << ", col " << col << ")";
}

RenderOptions bare_options(int w = 256, int h = 256) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.view_radius_m = 20.0;  // 6.4 pixels per metre at 256
  o.show_time = false;
  o.show_scale_bar = false;
  return o;
}

// A point of the box in its own frame: u along the heading, v to the left, in half extents.
Vec2 local(const OrientedBox& b, double u, double v) {
  return b.center_m + Vec2{b.cos_heading * u * 0.5 * b.length_m - b.sin_heading * v * 0.5 * b.width_m,
                           b.sin_heading * u * 0.5 * b.length_m + b.cos_heading * v * 0.5 * b.width_m};
}

TEST(OsmesaRenderer, ImageHasRequestedSizeAndLayout) {
  OsmesaRenderer r(bare_options(320, 200));
  const RgbImage img = r.render(SceneDrawing{});
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 200);
  ASSERT_EQ(img.rgb.size(), 320u * 200u * 3u);
  expect_colour(img, {5, 5}, kDefaultBackground, 0, "empty frame");
  expect_colour(img, {319, 199}, kDefaultBackground, 0, "empty frame");
}

TEST(OsmesaRenderer, AgentColourAtCentreBackgroundElsewhereRotationAtCorners) {
  const double heading = 30.0 * 3.14159265358979 / 180.0;
  const SceneDrawing scene = one_agent_scene({3.0, -2.0}, heading, "idm");
  const OrientedBox& box = scene.agents[0].box;
  const RenderOptions o = bare_options();
  OsmesaRenderer r(o);
  const RgbImage img = r.render(scene);
  const ViewTransform view = view_for(scene, o);
  const Rgb fill = role_colour("idm");

  expect_colour(img, view.to_pixel(box.center_m), fill, 3, "box centre");
  // Just inside each corner of the rotated box: the fill colour.
  for (double u : {-0.8, 0.8})
    for (double v : {-0.7, 0.7}) expect_colour(img, view.to_pixel(local(box, u, v)), fill, 3, "inside corner");
  // Corners of the same box unrotated (axis-aligned) lie outside the rotated one: background.
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) {
      const Vec2 p = box.center_m + Vec2{sx * 0.5 * box.length_m, sy * 0.5 * box.width_m};
      expect_colour(img, view.to_pixel(p), kDefaultBackground, 3, "unrotated corner");
    }
  // Beyond the front and the side: background. Far away: background.
  expect_colour(img, view.to_pixel(local(box, 1.3, 0.0)), kDefaultBackground, 3, "ahead of the box");
  expect_colour(img, view.to_pixel(local(box, 0.0, 1.6)), kDefaultBackground, 3, "beside the box");
  expect_colour(img, {10, 10}, kDefaultBackground, 0, "frame corner");
  expect_colour(img, {245, 245}, kDefaultBackground, 0, "frame corner");
}

TEST(OsmesaRenderer, HeadingMarkIsInTheFrontHalf) {
  const SceneDrawing scene = one_agent_scene({0.0, 0.0}, 2.0, "imap");
  const OrientedBox& box = scene.agents[0].box;
  const RenderOptions o = bare_options();
  OsmesaRenderer r(o);
  const RgbImage img = r.render(scene);
  const ViewTransform view = view_for(scene, o);
  const Rgb fill = role_colour("imap");
  const Vec2 front = view.to_pixel(local(box, 0.7, 0.0)), rear = view.to_pixel(local(box, -0.7, 0.0));
  const std::uint32_t pf = img.pixel(static_cast<int>(front.y), static_cast<int>(front.x));
  EXPECT_GT((pf >> 16) & 255, fill.r + 60u) << "the heading mark is lighter than the fill";
  expect_colour(img, rear, fill, 3, "rear half");
}

TEST(OsmesaRenderer, EgoUsesEgoColourAndCameraFollowsIt) {
  SceneDrawing scene = one_agent_scene({40.0, 25.0}, 0.0, "imap");
  scene.agents[0].is_ego = true;
  scene.ego_position_m = scene.agents[0].box.center_m;
  OsmesaRenderer r(bare_options());
  const RgbImage img = r.render(scene);
  expect_colour(img, {128, 128}, kEgoColour, 3, "ego at the frame centre");
}

TEST(OsmesaRenderer, RotateWithEgoPointsTheHeadingUp) {
  SceneDrawing scene = one_agent_scene({0.0, 0.0}, 0.4, "idm");
  scene.ego_heading_rad = 0.4;
  RenderOptions o = bare_options();
  o.rotate_with_ego = true;
  OsmesaRenderer r(o);
  const RgbImage img = r.render(scene);
  // Length 10 m along the heading -> 64 px up and down; width 4 m -> 25.6 px sideways. The
  // rear half keeps the plain fill colour.
  expect_colour(img, {128, 128 + 24}, role_colour("idm"), 3, "below the centre");
  expect_colour(img, {128 + 20, 128}, kDefaultBackground, 3, "right of the centre");
}

TEST(OsmesaRenderer, WholeSceneCameraFramesEverything) {
  SceneDrawing scene = one_agent_scene({0.0, 0.0}, 0.0, "idm");
  scene.agents.push_back(scene.agents[0]);
  scene.agents.back().box.center_m = {200.0, 100.0};
  scene.agents.back().role = "sampp";
  RenderOptions o = bare_options();
  o.camera = CameraMode::kWholeScene;
  OsmesaRenderer r(o);
  const RgbImage img = r.render(scene);
  const ViewTransform view = view_for(scene, o);
  for (const AgentDrawing& a : scene.agents) {
    const Vec2 p = view.to_pixel(a.box.center_m);
    ASSERT_GE(p.x, 0);
    ASSERT_LT(p.x, 256);
    expect_colour(img, p, role_colour(a.role), 3, "agent in the whole-scene frame");
  }
}

TEST(OsmesaRenderer, LabelsAppearOnlyWhenAsked) {
  const SceneDrawing scene = one_agent_scene({0.0, 0.0}, 0.0);
  RenderOptions o = bare_options();
  auto dark_pixels = [](const RgbImage& img, int rows, int cols) {
    int n = 0;
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) n += (img.pixel(r, c) >> 16) < 100;
    return n;
  };
  const int without = dark_pixels(OsmesaRenderer(o).render(scene), 40, 120);
  o.show_time = true;
  const int with = dark_pixels(OsmesaRenderer(o).render(scene), 40, 120);
  EXPECT_EQ(without, 0);
  EXPECT_GT(with, 50) << "the time label is drawn at the top left";
}

TEST(OsmesaRenderer, SameSceneTwiceGivesIdenticalBytes) {
  RenderOptions o;
  o.show_ids = true;
  OsmesaRenderer a(o), b(o);
  const SceneDrawing scene = busy_scene();
  const RgbImage first = a.render(scene);
  const RgbImage second = a.render(scene);
  const RgbImage other_instance = b.render(scene);
  EXPECT_TRUE(first == second);
  EXPECT_TRUE(first == other_instance);
  // The busy scene really drew something: many distinct pixels differ from the background.
  int drawn = 0;
  for (int r = 0; r < first.height; ++r)
    for (int c = 0; c < first.width; ++c) {
      const std::uint32_t p = first.pixel(r, c);
      drawn += p != ((kDefaultBackground.r << 16) | (kDefaultBackground.g << 8) | kDefaultBackground.b);
    }
  EXPECT_GT(drawn, 10000);
}

// Counts pixels strictly between the road-edge grey and the background: an aliased line has
// none, an anti-aliased one many along its length.
int intermediate_greys(const RgbImage& img) {
  const int edge = road_style(RoadType::kRoadEdge).colour.g, bg = kDefaultBackground.g;
  int n = 0;
  for (int row = 0; row < img.height; ++row)
    for (int col = 0; col < img.width; ++col) {
      const int g = (img.pixel(row, col) >> 8) & 255;
      n += g > edge + 20 && g < bg - 20;
    }
  return n;
}

TEST(OsmesaRenderer, LinesAreAntiAliasedWithAndWithoutMultisampling) {
  SceneDrawing scene;
  scene.ego_position_m = Vec2{0, 0};
  scene.roads.push_back({RoadType::kRoadEdge, {{-15, -10}, {15, 3}}});  // slanted
  RenderOptions o = bare_options();
  EXPECT_GT(intermediate_greys(OsmesaRenderer(o).render(scene)), 150) << "feathered edges";
  o.msaa_samples = 4;
  OsmesaRenderer msaa(o);
  EXPECT_GT(msaa.msaa_samples(), 1) << "llvmpipe offers multisampling";
  EXPECT_GT(intermediate_greys(msaa.render(scene)), 150);
}

TEST(OsmesaRenderer, BadOptionsAreErrors) {
  RenderOptions o;
  o.width = 4;
  EXPECT_THROW(OsmesaRenderer{o}, Error);
  o = {};
  o.view_radius_m = 0.0;
  EXPECT_THROW(OsmesaRenderer{o}, Error);
}

}  // namespace
}  // namespace imapsim
