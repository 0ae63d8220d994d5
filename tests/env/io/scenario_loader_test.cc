#include "tests/support/expect_error.h"
#include "env/io/scenario_loader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "env/core/error.h"
#include "env/io/gzip.h"
#include "tests/env/io/womd_test_scene.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

using nlohmann::json;
using testing::gzip_compress;
using testing::small_womd_scene;
using testing::temp_dir;
using testing::write_file;

// Runs `fn`, expects imapsim::Error, and returns its message (empty when none was thrown).
using testing::error_of;

std::string parse_error(const std::string& text) {
  return error_of([&] { parse_womd_json(text, "mem.json"); });
}
std::string scene_error(const json& scene) { return parse_error(scene.dump()); }

#define EXPECT_CONTAINS(haystack, needle) EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
    << "message: " << (haystack) << "\nexpected to contain: " << (needle)

// Same scene, sample by sample: valid samples bitwise, invalid ones only by their mask.
void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.scenario_id, b.scenario_id);
  EXPECT_EQ(a.num_steps, b.num_steps);
  EXPECT_EQ(a.current_step, b.current_step);
  EXPECT_EQ(a.ego_index, b.ego_index);
  EXPECT_EQ(a.ego_rule, b.ego_rule);
  ASSERT_EQ(a.tracks.size(), b.tracks.size());
  for (std::size_t i = 0; i < a.tracks.size(); ++i) {
    const Track &s = a.tracks[i], &t = b.tracks[i];
    EXPECT_EQ(s.id, t.id);
    EXPECT_EQ(s.type, t.type);
    EXPECT_EQ(s.length_m, t.length_m);
    EXPECT_EQ(s.width_m, t.width_m);
    EXPECT_EQ(s.valid, t.valid);
    EXPECT_EQ(s.goal_m, t.goal_m);
    for (std::size_t k = 0; k < s.valid.size(); ++k)
      if (s.valid[k]) {
        EXPECT_EQ(s.position_m[k], t.position_m[k]);
        EXPECT_EQ(s.velocity_mps[k], t.velocity_mps[k]);
        EXPECT_EQ(s.heading_rad[k], t.heading_rad[k]);
      }
  }
  ASSERT_EQ(a.road_graph.size(), b.road_graph.size());
  for (std::size_t i = 0; i < a.road_graph.size(); ++i) {
    EXPECT_EQ(a.road_graph.polylines()[i].type, b.road_graph.polylines()[i].type);
    EXPECT_EQ(a.road_graph.polylines()[i].points_m, b.road_graph.polylines()[i].points_m);
  }
  ASSERT_EQ(a.traffic_lights.size(), b.traffic_lights.size());
  for (std::size_t i = 0; i < a.traffic_lights.size(); ++i) {
    EXPECT_EQ(a.traffic_lights[i].lane_id, b.traffic_lights[i].lane_id);
    EXPECT_EQ(a.traffic_lights[i].state, b.traffic_lights[i].state);
    EXPECT_EQ(a.traffic_lights[i].stop_point_m, b.traffic_lights[i].stop_point_m);
  }
  EXPECT_EQ(a.metadata.sdc_track_index, b.metadata.sdc_track_index);
  EXPECT_EQ(a.metadata.tracks_to_predict, b.metadata.tracks_to_predict);
  EXPECT_EQ(a.metadata.objects_of_interest, b.metadata.objects_of_interest);
}

TEST(ScenarioLoader, FillsEveryField) {
  const Scenario s = parse_womd_json(small_womd_scene().dump(), "mem.json");
  EXPECT_EQ(s.name, "small_scene.json");
  EXPECT_EQ(s.scenario_id, "abc123");
  EXPECT_EQ(s.source, "mem.json");
  EXPECT_EQ(s.num_steps, 91);
  EXPECT_EQ(s.current_step, 10);
  EXPECT_DOUBLE_EQ(s.dt_s, 0.1);
  ASSERT_EQ(s.tracks.size(), 4u);
  EXPECT_EQ(s.tracks[0].id, 101);
  EXPECT_EQ(s.tracks[2].type, AgentType::kPedestrian);
  EXPECT_EQ(s.tracks[1].length_m, 5.0);
  EXPECT_EQ(s.tracks[1].width_m, 2.1);
  EXPECT_EQ(s.tracks[0].position_m[10], (Vec2{10.0, 0.0}));
  EXPECT_EQ(s.tracks[0].velocity_mps[10], (Vec2{10.0, 0.0}));
  EXPECT_EQ(s.tracks[1].heading_rad[10], 0.1);
  ASSERT_TRUE(s.tracks[0].goal_m.has_value());
  EXPECT_EQ(*s.tracks[0].goal_m, (Vec2{90.0, 0.0}));
  EXPECT_FALSE(s.tracks[1].valid_at(4));
  EXPECT_TRUE(s.tracks[1].valid_at(5));

  // Roads kept exactly as given, no resampling.
  ASSERT_EQ(s.road_graph.size(), 3u);
  EXPECT_EQ(s.road_graph.polylines()[0].type, RoadType::kLane);
  EXPECT_EQ(s.road_graph.polylines()[0].points_m,
            (std::vector<Vec2>{{0.0, 0.0}, {10.0, 0.0}, {20.0, 0.0}}));
  EXPECT_EQ(s.road_graph.polylines()[1].type, RoadType::kRoadEdge);
  EXPECT_EQ(s.road_graph.polylines()[2].type, RoadType::kStopSign);
  EXPECT_EQ(s.road_graph.polylines()[2].id, 2);

  ASSERT_EQ(s.traffic_lights.size(), 1u);
  const TrafficLight& light = s.traffic_lights[0];
  EXPECT_EQ(light.lane_id, 7);
  ASSERT_EQ(light.state.size(), 91u);
  EXPECT_EQ(light.state[7], SignalState::kUnknown);
  EXPECT_EQ(light.state[8], SignalState::kStop);
  EXPECT_EQ(light.state[9], SignalState::kGo);
  EXPECT_EQ(light.state[10], SignalState::kArrowStop);
  EXPECT_EQ(light.state[11], SignalState::kUnknown);
  EXPECT_EQ(light.stop_point_m, (Vec2{5.0, 1.0}));

  EXPECT_EQ(s.metadata.sdc_track_index, 3);
  EXPECT_EQ(s.metadata.tracks_to_predict, std::vector<int>{1});
  EXPECT_EQ(s.metadata.objects_of_interest, std::vector<int>{102});
  EXPECT_EQ(s.ego_index, 3);
  EXPECT_EQ(s.ego_rule, EgoRule::kSdcTrackIndex);
}

TEST(ScenarioLoader, NoIdMeansIndexAndNoNameMeansFileName) {
  json scene = small_womd_scene();
  for (auto& o : scene["objects"]) o.erase("id");
  scene.erase("name");
  const Scenario s = parse_womd_json(scene.dump(), "dir/some_file.json");
  EXPECT_EQ(s.tracks[2].id, 2);
  EXPECT_EQ(s.name, "some_file.json");
}

TEST(ScenarioLoader, EgoRuleWithoutMetadata) {
  json scene = small_womd_scene();
  scene.erase("metadata");
  Scenario s = parse_womd_json(scene.dump(), "mem.json");
  EXPECT_FALSE(s.metadata.sdc_track_index.has_value());
  EXPECT_TRUE(s.metadata.tracks_to_predict.empty());
  EXPECT_EQ(s.ego_rule, EgoRule::kNearestToCentroid);
  // objects[1] is nearest the centroid but misses steps 0..4, so the window rule passes it over.
  EXPECT_EQ(s.ego_index, 0);
  for (int t = 0; t < 5; ++t) {
    scene["objects"][1]["valid"][t] = true;
    scene["objects"][1]["position"][t] = {{"x", t + 15.0}, {"y", 3.5}};
    scene["objects"][1]["velocity"][t] = {{"x", 10.0}, {"y", 0.0}};
    scene["objects"][1]["heading"][t] = 0.1;
  }
  s = parse_womd_json(scene.dump(), "mem.json");
  EXPECT_EQ(s.ego_index, 1);
}

TEST(ScenarioLoader, InvalidSamplesNeverLeak) {
  Scenario s = parse_womd_json(small_womd_scene().dump(), "mem.json");
  // The -10000 / 0.0001 fillers are gone: invalid samples are NaN, valid ones are finite.
  for (const Track& t : s.tracks)
    for (int k = 0; k < s.num_steps; ++k) {
      EXPECT_EQ(t.valid_at(k), std::isfinite(t.position_m[k].x)) << "track " << t.id << " step " << k;
      EXPECT_EQ(t.valid_at(k), std::isfinite(t.heading_rad[k]));
      EXPECT_EQ(t.valid_at(k), std::isfinite(t.velocity_mps[k].y));
    }
  // Re-centring on the ego uses only valid samples: every valid sample stays within the scene's
  // extent (about 100 m), which a -10000 sentinel would break.
  transform_scenario(s, ego_frame(s, s.current_step));
  EXPECT_NEAR(s.ego().position_m[10].x, 0.0, 1e-9);
  for (const Track& t : s.tracks)
    for (int k = 0; k < s.num_steps; ++k)
      if (t.valid_at(k)) {
        EXPECT_LT(t.position_m[k].norm(), 200.0) << "track " << t.id << " step " << k;
      } else {
        EXPECT_TRUE(std::isnan(t.position_m[k].x));
      }
}

TEST(ScenarioLoader, TestSplitFileWithElevenSteps) {
  const Scenario s = parse_womd_json(small_womd_scene(11).dump(), "mem.json");
  EXPECT_EQ(s.num_steps, 11);
  EXPECT_FALSE(s.has_future());
  EXPECT_TRUE(s.ego().valid_at(10));
  // Ten steps cannot hold the current step 10.
  json short_scene = small_womd_scene(11);
  for (auto& o : short_scene["objects"])
    for (const char* k : {"position", "velocity", "heading", "valid"}) o[k].erase(10);
  short_scene["tl_states"] = json::object();
  EXPECT_CONTAINS(scene_error(short_scene), "at least 11");
}

TEST(ScenarioLoader, HeadingsInDegreesOnlyWhenAsked) {
  json scene = small_womd_scene();
  for (auto& h : scene["objects"][0]["heading"]) h = 90.0;
  EXPECT_EQ(parse_womd_json(scene.dump(), "m").tracks[0].heading_rad[10], 90.0);
  LoadOptions degrees;
  degrees.headings_in_degrees = true;
  EXPECT_NEAR(parse_womd_json(scene.dump(), "m", degrees).tracks[0].heading_rad[10], M_PI / 2, 1e-15);
}

TEST(ScenarioLoader, GzipAndPlainGiveIdenticalScenarios) {
  const auto dir = temp_dir();
  const std::string text = small_womd_scene().dump(2);
  // Content decides, not the name: the gzip file is called .json and the plain one .json.gz.
  const auto plain = write_file(dir / "scene.json.gz", text);
  const auto gz = write_file(dir / "scene.json", gzip_compress(text));
  const Scenario a = load_scenario(plain), b = load_scenario(gz);
  expect_same(a, b);
  EXPECT_EQ(a.source, plain.string());
  ASSERT_EQ(load_scenarios(gz.string()).size(), 1u);
  expect_same(load_scenarios(gz.string())[0], b);
  // Concatenated gzip members are one stream, as for gunzip.
  const auto two = write_file(dir / "two.gz", gzip_compress(text.substr(0, 100)) + gzip_compress(text.substr(100)));
  expect_same(load_scenario(two), a);
}

TEST(ScenarioLoader, RealSceneGzipAndPlainIdentical) {
  const auto gz = testing::source_dir() / "scenarios/womd";
  ASSERT_TRUE(std::filesystem::is_directory(gz));
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(gz)) {
    if (entry.path().extension() != ".gz") continue;
    const auto plain = write_file(temp_dir() / "plain.json", read_scenario_text(entry.path()));
    EXPECT_EQ(read_scenario_text(plain).front(), '{');
    const Scenario a = load_scenario(entry.path()), b = load_scenario(plain);
    expect_same(a, b);
    ++checked;
  }
  EXPECT_EQ(checked, 3);
}

// The three shipped scenes and the properties they were chosen for (scenarios/womd/README.md).
TEST(ScenarioLoader, ShippedScenes) {
  const auto dir = testing::source_dir() / "scenarios/womd";
  const Scenario demo = load_scenario(dir / "tfrecord-00132-of-00150_246.json.gz");
  EXPECT_EQ(demo.num_steps, 91);
  EXPECT_EQ(demo.ego_rule, EgoRule::kSdcTrackIndex);
  EXPECT_EQ(demo.ego_index, 13);
  EXPECT_GT(demo.ego().velocity_mps[10].norm(), 1.0);
  EXPECT_EQ(demo.metadata.tracks_to_predict.size(), 4u);

  const Scenario lights = load_scenario(dir / "tfrecord-00015-of-00150_a898cbc905050656.json.gz");
  EXPECT_EQ(lights.traffic_lights.size(), 7u);
  EXPECT_EQ(lights.ego_rule, EgoRule::kNearestToCentroid);
  EXPECT_TRUE(lights.ego().valid_over(0, 90));
  int observed = 0;
  for (const auto& light : lights.traffic_lights) {
    EXPECT_EQ(light.state.size(), 91u);
    for (SignalState st : light.state) observed += st != SignalState::kUnknown;
  }
  EXPECT_GT(observed, 0);

  const Scenario test_split = load_scenario(dir / "tfrecord-00000-of-00150_78.json.gz");
  EXPECT_EQ(test_split.num_steps, 11);
  EXPECT_FALSE(test_split.has_future());
  EXPECT_EQ(test_split.ego_index, 11);
}

// ---- errors: each names the file, the JSON path and what is wrong ----

TEST(ScenarioLoaderErrors, InvalidAndTruncatedJson) {
  std::string msg = parse_error("{\"name\": \"x\", \"objects\": [}");
  EXPECT_CONTAINS(msg, "mem.json: invalid JSON at byte 26");
  EXPECT_CONTAINS(msg, "objects");

  const std::string text = small_womd_scene().dump();
  msg = parse_error(text.substr(0, text.size() / 2));
  EXPECT_CONTAINS(msg, "invalid JSON at byte");
  EXPECT_CONTAINS(msg, "truncated");
  EXPECT_CONTAINS(parse_error(""), "invalid JSON at byte 0");
  EXPECT_CONTAINS(parse_error(text + "x"), "after the end of the top-level value");
  EXPECT_CONTAINS(parse_error("{\"extra\": [1,]}"), "invalid JSON");
  EXPECT_CONTAINS(parse_error("{\"name\": \"bad \\q escape\"}"), "invalid escape");
  EXPECT_CONTAINS(parse_error("{\"name\": \"\xff\"}"), "invalid UTF-8");
  EXPECT_CONTAINS(parse_error("{\"name\": \"\\ud800\"}"), "surrogate");
  EXPECT_CONTAINS(parse_error("{\"extra\": 01}"), "invalid JSON");
  EXPECT_CONTAINS(parse_error("{\"extra\": tru}"), "invalid JSON");
}

TEST(ScenarioLoaderErrors, NanAndInfinityLiterals) {
  const std::string text = small_womd_scene().dump();
  const auto at = text.find("\"heading\":[") + 11;
  for (const char* literal : {"NaN", "Infinity", "-Infinity"}) {
    std::string bad = text;
    bad.replace(at, 3, literal);  // the first heading, "0.0"
    const std::string msg = parse_error(bad);
    EXPECT_CONTAINS(msg, "invalid JSON at byte " + std::to_string(at));
    EXPECT_CONTAINS(msg, "not valid JSON");
    EXPECT_CONTAINS(msg, "objects[0].heading[0]");
  }
}

TEST(ScenarioLoaderErrors, MissingFields) {
  for (const char* field : {"position", "velocity", "heading", "valid", "width", "length", "type"}) {
    json scene = small_womd_scene();
    scene["objects"][2].erase(field);
    EXPECT_CONTAINS(scene_error(scene), "mem.json: objects[2]: missing field '" + std::string(field) + "'");
  }
  for (const char* field : {"objects", "roads"}) {
    json scene = small_womd_scene();
    scene.erase(field);
    EXPECT_CONTAINS(scene_error(scene), "missing field '" + std::string(field) + "'");
  }
  json scene = small_womd_scene();
  scene["objects"][1]["position"][7].erase("y");
  EXPECT_CONTAINS(scene_error(scene), "objects[1].position[7]: missing field 'y'");
  scene = small_womd_scene();
  scene["roads"][0].erase("type");
  EXPECT_CONTAINS(scene_error(scene), "roads[0]: missing field 'type'");
  scene = small_womd_scene();
  scene["tl_states"]["7"].erase("time_index");
  EXPECT_CONTAINS(scene_error(scene), "missing field 'time_index'");
}

TEST(ScenarioLoaderErrors, WrongTypes) {
  json scene = small_womd_scene();
  scene["objects"][3]["heading"][12] = "0.5";
  std::string msg = scene_error(scene);
  EXPECT_CONTAINS(msg, "mem.json: objects[3].heading[12]: expected a number but found a string");
  scene = small_womd_scene();
  scene["objects"][0]["width"] = "wide";
  EXPECT_CONTAINS(scene_error(scene), "objects[0].width: expected a number");
  scene = small_womd_scene();
  scene["objects"][0]["valid"][3] = 1;
  EXPECT_CONTAINS(scene_error(scene), "objects[0].valid[3]: expected a boolean");
  scene = small_womd_scene();
  scene["objects"][0]["id"] = 3.7;
  EXPECT_CONTAINS(scene_error(scene), "objects[0].id: expected an integer but found 3.7");
  scene = small_womd_scene();
  scene["metadata"]["sdc_track_index"] = 3.7;
  EXPECT_CONTAINS(scene_error(scene), "metadata.sdc_track_index: expected an integer but found 3.7");
  scene = small_womd_scene();
  scene["metadata"]["tracks_to_predict"][0]["track_index"] = 1e2;
  EXPECT_CONTAINS(scene_error(scene), "tracks_to_predict[0].track_index: expected an integer");
  scene = small_womd_scene();
  scene["objects"] = json::object();
  EXPECT_CONTAINS(scene_error(scene), "objects: expected an array but found an object");
  scene = small_womd_scene();
  scene["objects"][1]["position"][2] = json::array({1.0, 2.0});
  EXPECT_CONTAINS(scene_error(scene), "objects[1].position[2]: expected an object but found an array");
}

TEST(ScenarioLoaderErrors, LengthMismatches) {
  json scene = small_womd_scene();
  scene["objects"][1]["heading"].erase(90);
  EXPECT_CONTAINS(scene_error(scene), "objects[1]: length mismatch: heading has 90 entries but valid has 91");
  scene = small_womd_scene();
  scene["objects"][2]["valid"].push_back(true);
  EXPECT_CONTAINS(scene_error(scene), "objects[2]: length mismatch: position has 91 entries but valid has 92");
  scene = small_womd_scene();
  for (const char* k : {"position", "velocity", "heading", "valid"}) scene["objects"][3][k].erase(0);
  EXPECT_CONTAINS(scene_error(scene), "objects[3]: length mismatch: this object has 90 steps but objects[0] has 91");
  scene = small_womd_scene();
  scene["tl_states"]["7"]["x"].erase(0);
  EXPECT_CONTAINS(scene_error(scene), "tl_states[\"7\"]: length mismatch");
}

TEST(ScenarioLoaderErrors, EmptyObjects) {
  json scene = small_womd_scene();
  scene["objects"] = json::array();
  EXPECT_CONTAINS(scene_error(scene), "mem.json: objects: is empty");
}

TEST(ScenarioLoaderErrors, NonFiniteOrAbsurdAtValidSteps) {
  // 1e400 overflows a double: an error anywhere (nlohmann-json rejects it as well).
  json scene = small_womd_scene();
  scene["objects"][1]["heading"][2] = 12345.0;  // an invalid step
  std::string bad = scene.dump();
  const auto at = bad.find("12345.0");
  bad.replace(at, 7, "-1e400");
  EXPECT_CONTAINS(parse_error(bad), "mem.json: invalid JSON at byte " + std::to_string(at));
  EXPECT_CONTAINS(parse_error(bad), "in objects[1].heading[2]: number -1e400 overflows a double");
  // Finite but absurd numbers are errors at valid steps...
  scene = small_womd_scene();
  scene["objects"][0]["heading"][12] = 1e200;
  EXPECT_CONTAINS(scene_error(scene), "mem.json: objects[0].heading[12]: 1e+200 at a valid step is not finite or beyond");
  scene = small_womd_scene();
  scene["objects"][1]["position"][30]["x"] = 1e300;
  EXPECT_CONTAINS(scene_error(scene), "objects[1].position[30]: (1e+300, 3.5) at a valid step");
  scene = small_womd_scene();
  scene["objects"][1]["velocity"][30]["y"] = -5e4;
  EXPECT_CONTAINS(scene_error(scene), "objects[1].velocity[30]");
  scene = small_womd_scene();
  scene["roads"][1]["geometry"][1]["y"] = 1e308 * 10;  // nlohmann writes inf as null
  EXPECT_CONTAINS(scene_error(scene), "roads[1].geometry[1].y: expected a number but found null");
  scene = small_womd_scene();
  scene["roads"][1]["geometry"][1]["y"] = 3e9;
  EXPECT_CONTAINS(scene_error(scene), "roads[1].geometry[1]: (20, 3e+09) is not finite or beyond");
  scene = small_womd_scene();
  scene["objects"][0]["goalPosition"]["x"] = 7e7;
  EXPECT_CONTAINS(scene_error(scene), "objects[0].goalPosition");

  // ...while at an invalid step (objects[1] steps 0..4) any number is ignored.
  scene = small_womd_scene();
  scene["objects"][1]["heading"][2] = -1e300;
  scene["objects"][1]["position"][3]["x"] = 1e300;
  const Scenario s = parse_womd_json(scene.dump(), "mem.json");
  EXPECT_TRUE(std::isnan(s.tracks[1].heading_rad[2]));
  EXPECT_TRUE(std::isnan(s.tracks[1].position_m[3].x));
}

TEST(ScenarioLoaderErrors, ImplausibleSizes) {
  json scene = small_womd_scene();
  scene["objects"][2]["length"] = -1.0;
  EXPECT_CONTAINS(scene_error(scene), "mem.json: objects[2].length: -1 is not a plausible size");
  scene = small_womd_scene();
  scene["objects"][0]["width"] = 1e5;
  EXPECT_CONTAINS(scene_error(scene), "objects[0].width: 100000 is not a plausible size");
  // An object that is never valid never exists: its size does not matter.
  scene = small_womd_scene();
  for (auto& v : scene["objects"][2]["valid"]) v = false;
  scene["objects"][2]["length"] = -1.0;
  const Scenario s = parse_womd_json(scene.dump(), "mem.json");
  EXPECT_FALSE(s.tracks[2].goal_m.has_value());
}

TEST(ScenarioLoaderErrors, UnknownNamesAndDuplicates) {
  json scene = small_womd_scene();
  scene["roads"][1]["type"] = "highway";
  std::string msg = scene_error(scene);
  EXPECT_CONTAINS(msg, "mem.json: roads[1].type: unknown road type \"highway\"");
  EXPECT_CONTAINS(msg, "road_edge");
  scene = small_womd_scene();
  scene["objects"][1]["type"] = "truck";
  EXPECT_CONTAINS(scene_error(scene), "objects[1].type: unknown agent type \"truck\"");
  scene = small_womd_scene();
  scene["tl_states"]["7"]["state"][1] = "purple";
  EXPECT_CONTAINS(scene_error(scene), "tl_states[\"7\"].state[1]: unknown traffic-light state \"purple\"");
  scene = small_womd_scene();
  scene["tl_states"]["seven"] = scene["tl_states"]["7"];
  EXPECT_CONTAINS(scene_error(scene), "is not an integer lane id");
  scene = small_womd_scene();
  scene["tl_states"]["7"]["time_index"][2] = 91;  // steps are 0..90
  EXPECT_CONTAINS(scene_error(scene), "tl_states[\"7\"].time_index[2]: 91 is outside");
  scene = small_womd_scene();
  scene["objects"][3]["id"] = 101;
  EXPECT_CONTAINS(scene_error(scene), "objects[3].id: 101 duplicates objects[0].id");
  std::string text = small_womd_scene().dump();
  text.insert(1, "\"roads\": [],");
  EXPECT_CONTAINS(parse_error(text), "duplicate key \"roads\"");
  scene = small_womd_scene();
  scene["metadata"]["tracks_to_predict"][0]["track_index"] = 9;
  EXPECT_CONTAINS(scene_error(scene), "metadata.tracks_to_predict[0]: track_index 9 is outside");
  scene = small_womd_scene();
  scene["metadata"]["sdc_track_index"] = 1;
  for (int t = 0; t <= 10; ++t) scene["objects"][1]["valid"][t] = false;
  EXPECT_CONTAINS(scene_error(scene), "sdc_track_index 1 is not valid at the current step 10");
}

TEST(ScenarioLoaderErrors, AcceptsUnknownKeysAndLightForms) {
  json scene = small_womd_scene();
  scene["objects"][0]["mark_as_expert"] = {{"nested", {1, 2, {{"a", nullptr}}}}};
  scene["extra"] = "ignored";
  scene["tl_states"] = json::array();
  scene["metadata"]["tracks_to_predict"] = {2, 3};
  scene["name"] = "caf\u00e9 \"quoted\"";
  const Scenario s = parse_womd_json(scene.dump(), "mem.json");
  EXPECT_TRUE(s.traffic_lights.empty());
  EXPECT_EQ(s.metadata.tracks_to_predict, (std::vector<int>{2, 3}));
  EXPECT_EQ(s.name, "caf\u00e9 \"quoted\"");
  // \u escapes, including a surrogate pair, decode to UTF-8.
  std::string text = small_womd_scene().dump();
  text.replace(text.find("small_scene.json"), 16, "caf\\u00e9 \\ud83d\\ude97");
  EXPECT_EQ(parse_womd_json(text, "m").name, "caf\xc3\xa9 \xf0\x9f\x9a\x97");
  scene = small_womd_scene();
  scene["tl_states"]["7"]["state"] = {"LANE_STATE_STOP", "LANE_STATE_ARROW_GO", "unknown"};
  EXPECT_EQ(parse_womd_json(scene.dump(), "m").traffic_lights[0].state[9], SignalState::kArrowGo);
}

TEST(ScenarioLoaderErrors, DeepNestingIsAnErrorNotACrash) {
  std::string text = small_womd_scene().dump();
  text.insert(1, "\"deep\": " + std::string(100000, '[') + std::string(100000, ']') + ",");
  EXPECT_CONTAINS(parse_error(text), "nested deeper than 64 levels");
}

TEST(ScenarioLoaderErrors, Files) {
  const auto dir = temp_dir();
  EXPECT_CONTAINS(error_of([&] { load_scenario(dir / "missing.json"); }), "missing.json: no such file");
  EXPECT_CONTAINS(error_of([&] { load_scenario(write_file(dir / "empty.json", "")); }), "file is empty");
  EXPECT_CONTAINS(error_of([&] { load_scenario(write_file(dir / "list.json", "[1, 2]")); }),
                  "not a known scene format (known: womd-json");
  const auto scene = write_file(dir / "scene.json", small_womd_scene().dump());
  EXPECT_CONTAINS(error_of([&] { load_scenarios(scene.string() + ":3"); }), "takes no selector");
  // A directory is a folder of scenes (the "folder" format): one without any is an error.
  std::filesystem::create_directories(dir / "no_scenes");
  EXPECT_CONTAINS(error_of([&] { load_scenario(dir / "no_scenes"); }), "a folder without scene files");

  // A bad file name is part of every message.
  const auto bad = write_file(dir / "bad.json", "{\"objects\": [}");
  EXPECT_CONTAINS(error_of([&] { load_scenario(bad); }), bad.string() + ": invalid JSON at byte 13");
}

TEST(ScenarioLoaderErrors, CorruptGzip) {
  const auto dir = temp_dir();
  const std::string gz = gzip_compress(small_womd_scene().dump());
  std::string corrupt = gz;
  for (std::size_t i = corrupt.size() / 3; i < corrupt.size() / 3 + 16; ++i) corrupt[i] = static_cast<char>(corrupt[i] ^ 0x5a);
  const auto p = write_file(dir / "corrupt.json.gz", corrupt);
  EXPECT_CONTAINS(error_of([&] { load_scenario(p); }), p.string() + ": corrupt gzip data");
  const auto t = write_file(dir / "truncated.json.gz", gz.substr(0, gz.size() / 2));
  EXPECT_CONTAINS(error_of([&] { load_scenario(t); }), "truncated gzip data");
  const auto g = write_file(dir / "garbage.json.gz", gz + "garbage");
  EXPECT_CONTAINS(error_of([&] { load_scenario(g); }), "trailing garbage");
  // Broken header right after the magic.
  const auto h = write_file(dir / "header.json.gz", std::string("\x1f\x8b\x01\x00", 4) + gz.substr(4));
  EXPECT_CONTAINS(error_of([&] { load_scenario(h); }), "corrupt gzip data");
}

TEST(ScenarioLoaderErrors, DecompressionIsBounded) {
  // 10 MB of zeros compress to about 10 KB: with a 1 MB bound it must fail, not allocate.
  const std::string bomb = gzip_compress(std::string(10'000'000, '\0'));
  EXPECT_LT(bomb.size(), 20'000u);
  EXPECT_CONTAINS(error_of([&] { io::gunzip(bomb, "bomb.gz", 1'000'000); }),
                  "bomb.gz: gzip data decompresses to more than 1000000 bytes");
  EXPECT_EQ(io::gunzip(bomb, "bomb.gz", 10'000'000).size(), 10'000'000u);
}

TEST(ScenarioLoader, FormatRegistryListsJson) {
  ASSERT_FALSE(scenario_formats().empty());
  EXPECT_EQ(scenario_formats()[0].name, "womd-json");
  EXPECT_TRUE(scenario_formats()[0].probe("x", "  {\"name\""));
  EXPECT_TRUE(scenario_formats()[0].probe("x", gzip_compress("{\"a\": 1}")));
  EXPECT_FALSE(scenario_formats()[0].probe("x", gzip_compress("[1]")));
  EXPECT_FALSE(scenario_formats()[0].probe("x", "PK\x03\x04"));
  EXPECT_FALSE(scenario_formats()[0].probe("x", ""));
}

}  // namespace
}  // namespace imapsim
