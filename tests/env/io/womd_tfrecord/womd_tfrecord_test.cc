#include "tests/support/expect_error.h"
#include "env/io/womd_tfrecord/womd_tfrecord.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "env/core/error.h"
#include "env/io/womd_tfrecord/crc32c.h"
#include "tests/support/test_data.h"
#include "tests/env/io/womd_tfrecord/tfrecord_test_util.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;
using testing::serialize;
using testing::tiny_scenario_proto;

using testing::error_of;

fs::path val_tfrecord() { return testing::shared_data_dir() / "womd_tfrecord" / "val.tfrecord"; }

// Offsets of every record's length field in a TFRecord file, found by framing only.
std::vector<std::uint64_t> record_offsets(const fs::path& path) {
  TfRecordReader r(path.string());
  std::vector<std::uint64_t> out;
  while (r.skip()) out.push_back(r.offset());
  return out;
}

// ---- conversion of hand-built protos ----

TEST(WomdProto, ConvertsTracksMapAndLights) {
  const Scenario s = womd_scenario_from_proto(serialize(tiny_scenario_proto()), "tiny");
  EXPECT_EQ(s.scenario_id, "tiny01");
  EXPECT_EQ(s.num_steps, 11);
  EXPECT_EQ(s.current_step, 10);
  EXPECT_NEAR(s.dt_s, 0.1, 1e-12);
  ASSERT_EQ(s.tracks.size(), 2u);
  const Track& t = s.tracks[1];
  EXPECT_EQ(t.id, 101);
  EXPECT_EQ(t.type, AgentType::kVehicle);
  EXPECT_FLOAT_EQ(t.length_m, 4.5f);
  EXPECT_FLOAT_EQ(t.width_m, 2.0f);
  EXPECT_FALSE(t.valid_at(0));
  EXPECT_TRUE(t.valid_at(1));
  EXPECT_DOUBLE_EQ(t.position_m[3].x, 13.0);
  EXPECT_DOUBLE_EQ(t.position_m[3].y, 2.0);
  EXPECT_FLOAT_EQ(t.heading_rad[3], 0.25f);
  EXPECT_FLOAT_EQ(t.velocity_mps[3].x, 10.0f);
  ASSERT_TRUE(t.goal_m.has_value());
  EXPECT_DOUBLE_EQ(t.goal_m->x, 20.0);  // last valid position
  ASSERT_EQ(s.road_graph.size(), 2u);
  EXPECT_EQ(s.road_graph.polylines()[0].type, RoadType::kLane);
  EXPECT_EQ(s.road_graph.polylines()[0].id, 7);
  EXPECT_EQ(s.road_graph.polylines()[0].points_m.size(), 3u);
  EXPECT_EQ(s.road_graph.polylines()[1].type, RoadType::kStopSign);
  ASSERT_EQ(s.road_graph.polylines()[1].points_m.size(), 1u);
  EXPECT_DOUBLE_EQ(s.road_graph.polylines()[1].points_m[0].x, 15.0);
  ASSERT_EQ(s.traffic_lights.size(), 1u);
  EXPECT_EQ(s.traffic_lights[0].lane_id, 7);
  EXPECT_DOUBLE_EQ(s.traffic_lights[0].stop_point_m.x, 14.0);
  ASSERT_EQ(s.traffic_lights[0].state.size(), 11u);
  EXPECT_EQ(s.traffic_lights[0].state[0], SignalState::kGo);
  EXPECT_EQ(s.traffic_lights[0].state[10], SignalState::kStop);
}

TEST(WomdProto, EgoFollowsSdcTrackIndexOrTheJsonRule) {
  auto p = tiny_scenario_proto();
  Scenario s = womd_scenario_from_proto(serialize(p), "tiny");
  EXPECT_FALSE(s.metadata.sdc_track_index.has_value());
  EXPECT_EQ(s.ego_rule, EgoRule::kNearestToCentroid);
  EXPECT_EQ(s.ego_index, 0);  // only track 0 is valid over the whole window
  p.set_sdc_track_index(1);
  p.add_tracks_to_predict()->set_track_index(0);
  p.add_objects_of_interest(100);
  s = womd_scenario_from_proto(serialize(p), "tiny");
  EXPECT_EQ(s.ego_rule, EgoRule::kSdcTrackIndex);
  EXPECT_EQ(s.ego_index, 1);
  EXPECT_EQ(s.metadata.tracks_to_predict, std::vector<int>{0});
  EXPECT_EQ(s.metadata.objects_of_interest, std::vector<int>{100});
}

TEST(WomdProto, InconsistentContentIsAnErrorNamingTheField) {
  auto ragged = tiny_scenario_proto();
  ragged.mutable_tracks(1)->mutable_states()->RemoveLast();
  EXPECT_HAS(error_of([&] { womd_scenario_from_proto(serialize(ragged), "src"); }),
             "src: tracks[1] (id 101) has 10 states");

  auto bad_type = tiny_scenario_proto();
  bad_type.mutable_tracks(0)->set_object_type(9);
  EXPECT_HAS(error_of([&] { womd_scenario_from_proto(serialize(bad_type), "src"); }),
             "tracks[0].object_type 9");

  auto bad_predict = tiny_scenario_proto();
  bad_predict.add_tracks_to_predict()->set_track_index(5);
  EXPECT_HAS(error_of([&] { womd_scenario_from_proto(serialize(bad_predict), "src"); }),
             "tracks_to_predict track_index 5");

  auto nan_state = tiny_scenario_proto();
  nan_state.mutable_tracks(0)->mutable_states(4)->set_center_x(std::nan(""));
  EXPECT_HAS(error_of([&] { womd_scenario_from_proto(serialize(nan_state), "src"); }),
             "tracks[0] (id 100) state 4 is valid but holds a non-finite value");

  auto bad_sdc = tiny_scenario_proto();
  bad_sdc.set_sdc_track_index(7);
  EXPECT_HAS(error_of([&] { womd_scenario_from_proto(serialize(bad_sdc), "src"); }),
             "sdc_track_index 7");

  auto bad_light = tiny_scenario_proto();
  bad_light.mutable_dynamic_map_states(2)->mutable_lane_states(0)->set_state(12);
  EXPECT_HAS(error_of([&] { womd_scenario_from_proto(serialize(bad_light), "src"); }),
             "dynamic_map_states[2] lane 7 has state 12");

  EXPECT_HAS(error_of([&] { womd_scenario_from_proto("\xff\xff\xff", "src"); }),
             "src: not a parsable waymo.open_dataset.Scenario");
}

TEST(WomdProto, InvalidStatesAreNotCheckedForFiniteness) {
  auto p = tiny_scenario_proto();
  p.mutable_tracks(1)->mutable_states(0)->set_center_x(std::numeric_limits<double>::infinity());
  EXPECT_NO_THROW(womd_scenario_from_proto(serialize(p), "src"));
}

TEST(WomdProto, ScenarioIdWithoutFullParse) {
  EXPECT_EQ(womd_scenario_id(serialize(tiny_scenario_proto())), std::optional<std::string>("tiny01"));
  EXPECT_EQ(womd_scenario_id(""), std::nullopt);
  EXPECT_EQ(womd_scenario_id("\x2a\x05" "ab"), std::nullopt);  // length past the end
}

// ---- spec syntax ----

TEST(TfRecordSpec, ParsesSelectors) {
  const auto all = parse_tfrecord_spec("/d/val.tfrecord");
  EXPECT_EQ(all.path, "/d/val.tfrecord");
  EXPECT_FALSE(all.index || all.scenario_id);
  const auto idx = parse_tfrecord_spec("/d/val.tfrecord:12");
  EXPECT_EQ(idx.path, "/d/val.tfrecord");
  EXPECT_EQ(idx.index, 12);
  const auto id = parse_tfrecord_spec("c:/x/val.tfrecord@fcb5b4973f486e78");
  EXPECT_EQ(id.path, "c:/x/val.tfrecord");
  EXPECT_EQ(id.scenario_id, "fcb5b4973f486e78");
  const auto shard = parse_tfrecord_spec("training.tfrecord-00000-of-01000:3");
  EXPECT_EQ(shard.path, "training.tfrecord-00000-of-01000");
  EXPECT_EQ(shard.index, 3);
  // A ':' before the last '/' is part of the path.
  EXPECT_EQ(parse_tfrecord_spec("/a:b/val.tfrecord").path, "/a:b/val.tfrecord");
  // An existing file is taken whole, whatever its name holds.
  const auto odd = testing::write_file(testing::temp_dir() / "a@b:1", "");
  EXPECT_EQ(parse_tfrecord_spec(odd.string()).path, odd.string());
  EXPECT_HAS(error_of([] { parse_tfrecord_spec("v.tfrecord:x1"); }), "record index 'x1'");
  EXPECT_HAS(error_of([] { parse_tfrecord_spec("v.tfrecord:-1"); }), "record index '-1'");
  EXPECT_HAS(error_of([] { parse_tfrecord_spec("v.tfrecord@"); }), "empty record selector");
}

TEST(TfRecordSpec, ProbeRecognisesFramingByContent) {
  EXPECT_TRUE(probe_womd_tfrecord("x.bin", frame_tfrecord("abc")));
  EXPECT_FALSE(probe_womd_tfrecord("x.tfrecord", "{\"name\": 1, \"objects\": []}"));
  EXPECT_FALSE(probe_womd_tfrecord("x.tfrecord", "\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03\x00\x00"));
  EXPECT_FALSE(probe_womd_tfrecord("x.tfrecord", "short"));
  const std::string head = testing::read_file(val_tfrecord()).substr(0, 4096);
  EXPECT_TRUE(probe_womd_tfrecord(val_tfrecord(), head));
}

// ---- the real file ----

TEST(WomdTfRecord, LoadsEveryRecordOfTheSampleFile) {
  const auto all = load_womd_tfrecord(val_tfrecord().string());
  ASSERT_EQ(all.size(), 15u);
  int short_ones = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Scenario& s = all[i];
    EXPECT_EQ(s.name, "val.tfrecord:" + std::to_string(i));
    EXPECT_FALSE(s.scenario_id.empty());
    EXPECT_TRUE(s.num_steps == 91 || s.num_steps == 11) << s.num_steps;
    short_ones += s.num_steps == 11;
    EXPECT_GE(s.ego_index, 0);
    EXPECT_FALSE(s.road_graph.empty());
    EXPECT_HAS(s.source, "record " + std::to_string(i));
  }
  EXPECT_EQ(short_ones, 2);  // the two test-split scenes
}

TEST(WomdTfRecord, IndexAndScenarioIdSelectOneRecord) {
  const std::string path = val_tfrecord().string();
  const auto all = load_womd_tfrecord(path);
  const auto by_index = load_womd_tfrecord(path + ":7");
  ASSERT_EQ(by_index.size(), 1u);
  EXPECT_EQ(by_index[0].scenario_id, all[7].scenario_id);
  EXPECT_EQ(by_index[0].tracks.size(), all[7].tracks.size());
  const auto by_id = load_womd_tfrecord(path + "@" + all[11].scenario_id);
  ASSERT_EQ(by_id.size(), 1u);
  EXPECT_EQ(by_id[0].name, "val.tfrecord:11");
  EXPECT_HAS(error_of([&] { load_womd_tfrecord(path + ":15"); }), "record index 15 is past the end");
  EXPECT_HAS(error_of([&] { load_womd_tfrecord(path + "@nope"); }), "no usable record with scenario_id 'nope'");
}

TEST(WomdTfRecord, StreamReadsRecordByRecord) {
  WomdTfRecordStream stream(val_tfrecord().string());
  Scenario s;
  int n = 0;
  while (stream.next(s)) ++n;
  EXPECT_EQ(n, 15);
  EXPECT_EQ(stream.bytes_read(), fs::file_size(val_tfrecord()));
}

// ---- corruption on copies ----

class CorruptCopy : public ::testing::Test {
 protected:
  void SetUp() override {
    bytes_ = testing::read_file(val_tfrecord());
    offsets_ = record_offsets(val_tfrecord());
    ASSERT_EQ(offsets_.size(), 15u);
  }
  std::string write(const std::string& bytes) {
    return testing::write_file(testing::temp_dir() / "copy.tfrecord", bytes).string();
  }
  std::string bytes_;
  std::vector<std::uint64_t> offsets_;
};

TEST_F(CorruptCopy, TruncatedFileNamesFileRecordAndOffset) {
  const std::uint64_t cut = offsets_[3] + 1000;
  const std::string path = write(bytes_.substr(0, cut));
  const std::string msg = error_of([&] { load_womd_tfrecord(path); });
  EXPECT_HAS(msg, path);
  EXPECT_HAS(msg, "record 3 at byte " + std::to_string(offsets_[3]));
  EXPECT_HAS(msg, "truncated");
  // Truncation is not skippable: nothing after it exists.
  EXPECT_HAS(error_of([&] { load_womd_tfrecord(path, {.skip_corrupt = true}); }), "truncated");
  // But the records before it are still reachable one by one.
  EXPECT_EQ(load_womd_tfrecord(path + ":2").size(), 1u);
}

TEST_F(CorruptCopy, FlippedDataByteFailsOrIsSkippedAndReported) {
  std::string b = bytes_;
  b[offsets_[2] + 12 + 5000] ^= 0x04;
  const std::string path = write(b);
  const std::string msg = error_of([&] { load_womd_tfrecord(path); });
  EXPECT_HAS(msg, "record 2 at byte " + std::to_string(offsets_[2]));
  EXPECT_HAS(msg, "data CRC mismatch");
  std::vector<TfRecordProblem> skipped;
  const auto loaded = load_womd_tfrecord(path, {.skip_corrupt = true}, &skipped);
  EXPECT_EQ(loaded.size(), 14u);
  ASSERT_EQ(skipped.size(), 1u);
  EXPECT_EQ(skipped[0].index, 2);
  EXPECT_EQ(skipped[0].offset, offsets_[2]);
  EXPECT_EQ(loaded[2].name, "copy.tfrecord:3");
  // Asking for the bad record itself under skip_corrupt gives nothing, reported.
  EXPECT_TRUE(load_womd_tfrecord(path + ":2", {.skip_corrupt = true}, &skipped).empty());
  EXPECT_EQ(skipped.size(), 1u);
}

TEST_F(CorruptCopy, BadLengthCrcStopsEvenWhenSkipping) {
  std::string b = bytes_;
  b[offsets_[5] + 9] ^= 0x10;
  const std::string path = write(b);
  for (bool skip : {false, true}) {
    const std::string msg = error_of([&] { load_womd_tfrecord(path, {.skip_corrupt = skip}); });
    EXPECT_HAS(msg, "record 5 at byte " + std::to_string(offsets_[5]));
    EXPECT_HAS(msg, "length CRC mismatch");
  }
}

TEST_F(CorruptCopy, OversizedLengthIsRefused) {
  // A huge length with its CRC recomputed: only the size bounds stop it.
  std::string b = bytes_;
  const std::uint64_t huge = 1ull << 50;
  char* h = b.data() + offsets_[4];
  for (int i = 0; i < 8; ++i) h[i] = static_cast<char>((huge >> (8 * i)) & 0xFF);
  const std::uint32_t crc = mask_crc32c(crc32c(h, 8));
  for (int i = 0; i < 4; ++i) h[8 + i] = static_cast<char>((crc >> (8 * i)) & 0xFF);
  const std::string path = write(b);
  const std::string msg = error_of([&] { load_womd_tfrecord(path); });
  EXPECT_HAS(msg, "record 4 at byte " + std::to_string(offsets_[4]));
  EXPECT_HAS(msg, "length 1125899906842624");
  // Every real record is over a 100 kB limit: each is refused, or skipped when allowed.
  const std::string original = write(bytes_);
  EXPECT_HAS(error_of([&] { load_womd_tfrecord(original, {.max_record_bytes = 100000}); }),
             "exceeds the maximum record size 100000");
  std::vector<TfRecordProblem> skipped;
  EXPECT_TRUE(load_womd_tfrecord(original, {.max_record_bytes = 100000, .skip_corrupt = true}, &skipped).empty());
  EXPECT_EQ(skipped.size(), 15u);
}

TEST_F(CorruptCopy, UnparsableProtoInAValidFrame) {
  const std::string good = bytes_.substr(offsets_[0], offsets_[1] - offsets_[0]);
  const std::string path = write(good + frame_tfrecord("\x0a\xff\xff\xff\xff\x0f garbage") + good);
  const std::string msg = error_of([&] { load_womd_tfrecord(path); });
  EXPECT_HAS(msg, path + " record 1 at byte " + std::to_string(good.size()));
  EXPECT_HAS(msg, "not a parsable waymo.open_dataset.Scenario");
  std::vector<TfRecordProblem> skipped;
  EXPECT_EQ(load_womd_tfrecord(path, {.skip_corrupt = true}, &skipped).size(), 2u);
  ASSERT_EQ(skipped.size(), 1u);
  EXPECT_EQ(skipped[0].index, 1);
}

}  // namespace
}  // namespace imapsim
