#include "render/frame_mesh.h"

#include <gtest/gtest.h>

#include "tests/render/test_scenes.h"

namespace imapsim {
namespace {

TEST(ViewTransform, FollowEgoCentresTheEgo) {
  SceneDrawing s = testing::one_agent_scene({10.0, 5.0}, 0.0);
  s.ego_position_m = Vec2{10.0, 5.0};
  RenderOptions o;
  o.width = 400;
  o.height = 200;
  o.view_radius_m = 25.0;
  const ViewTransform v = view_for(s, o);
  EXPECT_DOUBLE_EQ(v.to_pixel({10.0, 5.0}).x, 200.0);
  EXPECT_DOUBLE_EQ(v.to_pixel({10.0, 5.0}).y, 100.0);
  EXPECT_DOUBLE_EQ(v.pixels_per_m, 4.0);  // 100 px from the centre to the nearer edge = 25 m
  EXPECT_LT(v.to_pixel({10.0, 6.0}).y, 100.0) << "world y up is image row up";
}

TEST(ViewTransform, NoEgoFallsBackToWholeScene) {
  SceneDrawing s;
  s.roads.push_back({RoadType::kLane, {{-100, 0}, {100, 0}}});
  RenderOptions o;
  const ViewTransform v = view_for(s, o);
  EXPECT_GE(v.to_pixel({-100, 0}).x, 0.0);
  EXPECT_LE(v.to_pixel({100, 0}).x, 512.0);
}

TEST(FrameMesh, CullsGeometryOutsideTheFrame) {
  SceneDrawing near = testing::one_agent_scene({0.0, 0.0}, 0.0), far = near;
  far.agents[0].box.center_m = {5000.0, 0.0};
  RenderOptions o;
  o.show_time = o.show_scale_bar = false;
  FrameMesh a, b;
  build_frame_mesh(near, o, a);
  build_frame_mesh(far, o, b);
  EXPECT_GT(a.vertex_count(), 0u);
  EXPECT_EQ(b.vertex_count(), 0u);
  EXPECT_EQ(a.xy.size() / 2, a.rgba.size() / 4);
}

TEST(FrameMesh, GroundTruthIsDashed) {
  SceneDrawing s;
  s.ego_position_m = Vec2{0, 0};
  TrajectoryOverlay t{OverlayKind::kGroundTruth, {{-30, 0}, {30, 0}}, std::nullopt};
  s.overlays.push_back(t);
  RenderOptions o;
  o.show_time = o.show_scale_bar = o.show_legend = false;  // count the line's triangles only
  FrameMesh dashed, solid;
  build_frame_mesh(s, o, dashed);
  s.overlays[0].kind = OverlayKind::kPrediction;
  build_frame_mesh(s, o, solid);
  EXPECT_GT(dashed.vertex_count(), 4 * solid.vertex_count()) << "one quad per dash";
}

}  // namespace
}  // namespace imapsim
