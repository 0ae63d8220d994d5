#include "render/legend.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "render/bitmap_font.h"
#include "tests/render/test_scenes.h"

namespace imapsim {
namespace {

using testing::one_agent_scene;

RenderOptions frame(int w = 512, int h = 512) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.view_radius_m = 40.0;
  return o;
}

std::vector<std::string> labels(const std::vector<LegendEntry>& entries) {
  std::vector<std::string> out;
  for (const LegendEntry& e : entries) out.push_back(e.label);
  return out;
}

std::vector<LegendEntry> entries_of(const SceneDrawing& s, const RenderOptions& o = frame()) {
  return legend_entries(s, view_for(s, o));
}

AgentDrawing agent(Vec2 c, const std::string& role, std::int64_t id) {
  AgentDrawing a;
  a.box = testing::make_box(c, 0.0, 4.5, 1.9);
  a.role = role;
  a.track_id = id;
  return a;
}

TEST(LegendLabels, ReadableNamesForRolesOverlaysAndSignals) {
  EXPECT_EQ(role_label("imap"), "IMAP policy");
  EXPECT_EQ(role_label("log_replay"), "log replay");
  EXPECT_EQ(role_label("constant_velocity"), "constant velocity");
  EXPECT_EQ(role_label("idm"), "IDM");
  EXPECT_EQ(role_label("sampp"), "SAMPP");
  EXPECT_EQ(role_label("my_planner"), "my planner") << "other roles by their name";
  EXPECT_EQ(role_label(""), "unknown");
  EXPECT_EQ(overlay_label(OverlayKind::kEgoPlan), "ego plan");
  EXPECT_EQ(overlay_label(OverlayKind::kPrediction), "predictions");
  EXPECT_EQ(overlay_label(OverlayKind::kCemSample), "CEM samples");
  EXPECT_EQ(overlay_label(OverlayKind::kGroundTruth), "logged future");
  EXPECT_EQ(signal_label(SignalState::kStop), "red light");
  EXPECT_EQ(signal_label(SignalState::kCaution), "amber light");
  EXPECT_EQ(signal_label(SignalState::kGo), "green light");
  EXPECT_EQ(signal_label(SignalState::kArrowGo), "green arrow");
  EXPECT_EQ(signal_label(SignalState::kFlashingStop), "flashing red");
  EXPECT_EQ(signal_label(SignalState::kUnknown), "unknown light");
}

TEST(LegendEntries, EmptySceneHasNoLegend) {
  EXPECT_TRUE(entries_of(SceneDrawing{}).empty());
  EXPECT_FALSE(layout_legend({}, 512, 512).visible);
}

TEST(LegendEntries, OneRowPerPresentRoleEgoFirstInAFixedOrder) {
  SceneDrawing s;
  s.ego_position_m = Vec2{0, 0};
  s.agents = {agent({-10, 0}, "log_replay", 1), agent({10, 0}, "idm", 2), agent({0, 10}, "log_replay", 3),
              agent({0, -10}, "zz_custom", 4), agent({5, 5}, "imap", 5), agent({0, 0}, "imap", 6)};
  s.agents.back().is_ego = true;  // the ego's own role is not listed for it
  const auto e = entries_of(s);
  EXPECT_EQ(labels(e), (std::vector<std::string>{"ego", "IMAP policy", "IDM", "log replay", "zz custom"}));
  EXPECT_EQ(e[0].swatch, LegendSwatch::kAgent);
  EXPECT_EQ(e[0].colour, kEgoColour);
  EXPECT_EQ(e[1].colour, role_colour("imap"));
  EXPECT_EQ(e[4].colour, role_colour("zz_custom"));
}

TEST(LegendEntries, OnlyWhatTheFrameShows) {
  SceneDrawing s = one_agent_scene({0, 0}, 0.0, "idm");
  s.agents.push_back(agent({500, 0}, "sampp", 8));  // 500 m away: outside a 40 m view
  s.overlays.push_back({OverlayKind::kPrediction, {{600, 0}, {610, 0}}, 8});
  s.overlays.push_back({OverlayKind::kEgoPlan, {{0, 0}}, std::nullopt});  // one point: no line drawn
  s.traffic_lights.push_back({1, {700, 0}, SignalState::kStop});
  EXPECT_EQ(labels(entries_of(s)), (std::vector<std::string>{"IDM"}));
  RenderOptions whole = frame();
  whole.camera = CameraMode::kWholeScene;  // now the far agent is in the frame
  EXPECT_EQ(labels(entries_of(s, whole)), (std::vector<std::string>{"SAMPP", "IDM"}));
}

TEST(LegendEntries, OverlayKindsLightStatesAndRingsPresentOnly) {
  SceneDrawing s = one_agent_scene({0, 0}, 0.0, "imap");
  s.agents[0].collided = true;
  s.agents.push_back(agent({8, 8}, "imap", 9));
  s.agents.back().offroad = true;
  for (OverlayKind k : {OverlayKind::kGroundTruth, OverlayKind::kEgoPlan, OverlayKind::kGroundTruth})
    s.overlays.push_back({k, {{0, 0}, {5, 1}}, std::nullopt});
  s.traffic_lights = {{1, {3, 3}, SignalState::kGo},
                      {2, {4, 3}, SignalState::kStop},
                      {3, {5, 3}, SignalState::kGo},
                      {4, {6, 3}, SignalState::kArrowCaution},
                      {5, {7, 3}, SignalState::kUnknown}};
  const auto e = entries_of(s);
  EXPECT_EQ(labels(e), (std::vector<std::string>{"IMAP policy", "ego plan", "logged future", "red light",
                                                 "green light", "amber arrow", "unknown light", "collided",
                                                 "offroad"}));
  const auto red = std::find_if(e.begin(), e.end(), [](const LegendEntry& x) { return x.label == "red light"; });
  EXPECT_EQ(red->swatch, LegendSwatch::kTrafficLight);
  EXPECT_EQ(red->signal, SignalState::kStop);
  EXPECT_EQ(red->colour, kSignalRed);
  EXPECT_EQ(e[1].swatch, LegendSwatch::kOverlay);
  EXPECT_EQ(e[1].overlay, OverlayKind::kEgoPlan);
  EXPECT_EQ(e.back().colour, kOffroadRing);
}

TEST(LegendEntries, CollidedAndOffroadAgentShowsOnlyTheCollidedRing) {
  SceneDrawing s = one_agent_scene({0, 0}, 0.0, "idm");
  s.agents[0].collided = s.agents[0].offroad = true;  // the frame draws the collided ring only
  EXPECT_EQ(labels(entries_of(s)), (std::vector<std::string>{"IDM", "collided"}));
}

TEST(LegendLayout, TopRightInsideTheFrameRowsBelowEachOther) {
  const std::vector<LegendEntry> e = {{LegendSwatch::kAgent, "ego", kEgoColour},
                                      {LegendSwatch::kAgent, "constant velocity", role_colour("constant_velocity")}};
  const LegendLayout L = layout_legend(e, 512, 512);
  ASSERT_TRUE(L.visible);
  EXPECT_EQ(L.dropped, 0);
  ASSERT_EQ(L.rows.size(), 2u);
  EXPECT_GT(L.box.left, 256) << "right half";
  EXPECT_LT(L.box.bottom, 256) << "top half";
  EXPECT_LE(L.box.right, 512);
  EXPECT_GE(L.box.top, 0);
  for (const LegendRow& r : L.rows) {
    EXPECT_TRUE(L.box.contains(r.swatch.left, r.swatch.top));
    EXPECT_TRUE(L.box.contains(r.swatch.right - 1, r.swatch.bottom - 1));
    EXPECT_GE(r.text_col, r.swatch.right);
    EXPECT_LE(r.text_col + font::text_width(r.entry.label) * L.text_scale, L.box.right);
  }
  EXPECT_GE(L.rows[1].swatch.top, L.rows[0].swatch.bottom);
  EXPECT_EQ(L.rows[1].entry.label, "constant velocity");
}

TEST(LegendLayout, ScalesWithTheFrame) {
  const std::vector<LegendEntry> e = {{LegendSwatch::kAgent, "IDM", role_colour("idm")}};
  const LegendLayout small = layout_legend(e, 512, 512), big = layout_legend(e, 2048, 2048);
  ASSERT_TRUE(small.visible && big.visible);
  EXPECT_EQ(small.text_scale, 1);
  EXPECT_EQ(big.text_scale, 4);
  EXPECT_EQ(big.box.right - big.box.left, 4 * (small.box.right - small.box.left));
  EXPECT_EQ(big.box.bottom - big.box.top, 4 * (small.box.bottom - small.box.top));
}

TEST(LegendLayout, ShortFramesDropRowsBehindANote) {
  std::vector<LegendEntry> e;
  for (int i = 0; i < 12; ++i) e.push_back({LegendSwatch::kAgent, "role " + std::to_string(i), role_colour("x")});
  const LegendLayout L = layout_legend(e, 512, 60);
  ASSERT_TRUE(L.visible);
  ASSERT_GE(L.rows.size(), 2u);
  EXPECT_LT(L.rows.size(), e.size());
  EXPECT_EQ(L.dropped, static_cast<int>(e.size() - (L.rows.size() - 1)));
  EXPECT_EQ(L.rows.back().entry.swatch, LegendSwatch::kNote);
  // 60 pixels leave room for 5 rows at this scale: 4 entries and the note for the other 8.
  EXPECT_EQ(L.dropped, 8);
  EXPECT_EQ(L.rows.back().entry.label, "+8 more");
  EXPECT_LE(L.box.bottom, 60);
  EXPECT_EQ(L.rows[0].entry.label, "role 0") << "the first rows are kept";
}

TEST(LegendLayout, NarrowFramesShortenLabelsTinyFramesShowNone) {
  const std::vector<LegendEntry> e = {{LegendSwatch::kAgent, "constant velocity", role_colour("constant_velocity")}};
  const LegendLayout narrow = layout_legend(e, 80, 512);
  ASSERT_TRUE(narrow.visible);
  const std::string& label = narrow.rows[0].entry.label;
  EXPECT_LT(label.size(), std::string("constant velocity").size());
  EXPECT_EQ(label.back(), '.');
  EXPECT_GE(narrow.box.left, 0);
  EXPECT_LE(narrow.box.right, 80);
  for (auto [w, h] : {std::pair{16, 16}, std::pair{30, 512}, std::pair{512, 12}})
    EXPECT_FALSE(layout_legend(e, w, h).visible) << w << "x" << h;
}

}  // namespace
}  // namespace imapsim
