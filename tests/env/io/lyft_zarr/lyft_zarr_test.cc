#include "tests/support/expect_error.h"
#include "env/io/lyft_zarr/lyft_zarr.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "env/core/error.h"
#include "env/io/lyft_zarr/zarr_array.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;

using testing::error_of;

fs::path sample() { return testing::shared_data_dir() / "lyft" / "single_scene.zarr"; }

// A writable copy of the sample dataset (the shared copy is read-only).
fs::path copy_sample() {
  const fs::path dst = testing::temp_dir() / "copy.zarr";
  fs::copy(sample(), dst, fs::copy_options::recursive);
  for (const auto& e : fs::recursive_directory_iterator(dst))
    fs::permissions(e.path(), fs::perms::owner_read | fs::perms::owner_write |
                                  (e.is_directory() ? fs::perms::owner_exec : fs::perms::none),
                    fs::perm_options::add);
  fs::permissions(dst, fs::perms::owner_all, fs::perm_options::add);
  return dst;
}

// ---- dtype parsing ----

TEST(ZarrDtype, ParsesStructuredRecordsWithSubArrays) {
  const ZarrDtype d = parse_zarr_dtype(
      R"([["centroid", "<f8", [2]], ["extent", "<f4", [3]], ["host", "<U16"], ["rot", "<f8", [3, 3]],
          ["id", "<u8"], ["flag", "|b1"], ["be", ">i4"]])",
      "t");
  ASSERT_EQ(d.fields.size(), 7u);
  EXPECT_EQ(d.fields[0].offset, 0u);
  EXPECT_EQ(d.fields[1].offset, 16u);
  EXPECT_EQ(d.fields[2].offset, 28u);
  EXPECT_EQ(d.fields[2].item_bytes, 64);  // UCS-4
  EXPECT_EQ(d.fields[3].offset, 92u);
  EXPECT_EQ(d.fields[3].count(), 9u);
  EXPECT_EQ(d.fields[4].offset, 164u);
  EXPECT_EQ(d.fields[5].offset, 172u);
  EXPECT_TRUE(d.fields[6].big_endian);
  EXPECT_EQ(d.record_bytes, 177u);
  ASSERT_NE(d.find("rot"), nullptr);
  EXPECT_EQ(d.find("nope"), nullptr);

  const ZarrDtype plain = parse_zarr_dtype(R"("<i8")", "t");
  EXPECT_EQ(plain.record_bytes, 8u);
  EXPECT_EQ(plain.fields[0].kind, 'i');
}

TEST(ZarrDtype, ConvertsBytesByTypeAndEndianness) {
  const ZarrDtype d = parse_zarr_dtype(R"([["a", "<f4"], ["b", ">i2"], ["c", "<u1", [2]]])", "t");
  unsigned char rec[8];
  const float a = -1.5f;
  std::memcpy(rec, &a, 4);
  rec[4] = 0xFF, rec[5] = 0xFE;  // big-endian int16 -2
  rec[6] = 7, rec[7] = 200;
  EXPECT_DOUBLE_EQ(ZarrArray::number(rec, d.fields[0]), -1.5);
  EXPECT_EQ(ZarrArray::integer(rec, d.fields[1]), -2);
  EXPECT_EQ(ZarrArray::integer(rec, d.fields[2], 1), 200);
}

TEST(ZarrDtype, RejectsWhatItCannotRead) {
  EXPECT_HAS(error_of([] { parse_zarr_dtype(R"([["z", "<c16"]])", "a/.zarray"); }),
             "a/.zarray: field 'z' has unsupported dtype '<c16'");
  EXPECT_HAS(error_of([] { parse_zarr_dtype(R"([["z", "f8"]])", "a"); }), "expected e.g. '<f8'");
  EXPECT_HAS(error_of([] { parse_zarr_dtype(R"([["n", [["x", "<f8"]]]])", "a"); }), "nested structure");
  EXPECT_HAS(error_of([] { parse_zarr_dtype(R"([["x", "<f8"], ["x", "<f4"]])", "a"); }), "field 'x' twice");
  EXPECT_HAS(error_of([] { parse_zarr_dtype(R"([["x", "<f8", [-1]]])", "a"); }), "bad shape");
}

// ---- the sample scene ----

// Raw values below were read independently of this reader (Python struct over libblosc's
// blosc_decompress via ctypes) from the shared sample.
TEST(LyftZarr, LoadsTheSampleScene) {
  const auto scenes = load_lyft_zarr(sample().string());
  ASSERT_EQ(scenes.size(), 1u);
  const Scenario& s = scenes[0];
  EXPECT_EQ(s.name, "single_scene.zarr:0");
  EXPECT_EQ(s.num_steps, ZarrArray(sample() / "frames").size());  // one scene: all frames
  EXPECT_EQ(s.num_steps, 248);
  EXPECT_EQ(s.current_step, 10);
  EXPECT_NEAR(s.dt_s, 0.1, 2e-3);
  EXPECT_TRUE(s.road_graph.empty());
  EXPECT_TRUE(s.traffic_lights.empty());
  EXPECT_EQ(s.ego_index, 0);
  EXPECT_EQ(s.ego_rule, EgoRule::kSdcTrackIndex);

  const Track& ego = s.ego();
  EXPECT_EQ(ego.id, kLyftEgoTrackId);
  EXPECT_TRUE(ego.valid_over(0, s.num_steps - 1));
  EXPECT_DOUBLE_EQ(ego.position_m[0].x, -664.1021118164062);
  EXPECT_DOUBLE_EQ(ego.position_m[0].y, 1069.4739990234375);
  EXPECT_NEAR(ego.heading_rad[0], 2.287772284637888, 1e-12);
  EXPECT_NEAR(ego.heading_rad[100], 2.3224074041308316, 1e-12);

  // Agent counts per frame: every agent record is one valid non-ego sample.
  const std::int64_t agent_records = ZarrArray(sample() / "agents").size();
  std::int64_t samples = 0;
  std::vector<int> per_frame(s.num_steps, 0);
  for (std::size_t i = 1; i < s.tracks.size(); ++i)
    for (int t = 0; t < s.num_steps; ++t)
      if (s.tracks[i].valid_at(t)) ++samples, ++per_frame[t];
  EXPECT_EQ(samples, agent_records);
  EXPECT_EQ(per_frame[0], 87);
  EXPECT_EQ(per_frame[1], 97);
  EXPECT_EQ(per_frame[100], 77);
  EXPECT_EQ(per_frame[247], 134);
  EXPECT_EQ(s.tracks.size(), 1u + 1653u);  // distinct track ids, plus the ego

  // The first agent record: track 1, a car (label 3), parked.
  const int first = s.find_track(1);
  ASSERT_GE(first, 1);
  const Track& t1 = s.tracks[first];
  EXPECT_TRUE(t1.valid_at(0));
  EXPECT_DOUBLE_EQ(t1.position_m[0].x, -655.0326538085938);
  EXPECT_DOUBLE_EQ(t1.position_m[0].y, 1059.1473388671875);
  EXPECT_FLOAT_EQ(static_cast<float>(t1.heading_rad[0]), 2.2688229084014893f);
  EXPECT_EQ(t1.type, AgentType::kVehicle);
  // Track 20 in frame 100 (third agent of the frame).
  const Track& t20 = s.tracks[s.find_track(20)];
  ASSERT_TRUE(t20.valid_at(100));
  EXPECT_DOUBLE_EQ(t20.position_m[100].x, -725.6466674804688);
  EXPECT_FLOAT_EQ(static_cast<float>(t20.velocity_mps[100].x), -10.071904182434082f);
  EXPECT_FLOAT_EQ(static_cast<float>(t20.velocity_mps[100].y), 11.311595916748047f);
}

TEST(LyftZarr, EgoPoseIsContinuous) {
  const Scenario s = load_lyft_zarr(sample().string() + ":0").at(0);
  const Track& ego = s.ego();
  for (int t = 1; t < s.num_steps; ++t) {
    const Vec2 d = ego.position_m[t] - ego.position_m[t - 1];
    EXPECT_LT(d.norm(), 40.0 * s.dt_s) << "step " << t;  // under 40 m/s
    EXPECT_LT(std::abs(wrap_angle(ego.heading_rad[t] - ego.heading_rad[t - 1])), 0.3) << "step " << t;
    // The differenced velocity agrees with the displacement.
    const Vec2 v_mid = 0.5 * (ego.velocity_mps[t] + ego.velocity_mps[t - 1]);
    EXPECT_LT((v_mid - (1.0 / s.dt_s) * d).norm(), 2.0) << "step " << t;
  }
  // Moving roughly along its heading (the log drives forward).
  const Vec2 v = ego.velocity_mps[100];
  if (v.norm() > 1.0) {
    const double motion = std::atan2(v.y, v.x);
    EXPECT_LT(std::abs(wrap_angle(motion - ego.heading_rad[100])), 0.3);
  }
}

TEST(LyftZarr, ReadsEachChunkOnce) {
  ZarrArray agents(sample() / "agents");
  for (std::int64_t i = 0; i < agents.size(); ++i) agents.record(i);
  EXPECT_EQ(agents.chunks_loaded(), (agents.size() + agents.chunk_records() - 1) / agents.chunk_records());
}

TEST(LyftZarr, SpecAndProbe) {
  EXPECT_TRUE(probe_lyft_zarr(sample(), ""));
  EXPECT_FALSE(probe_lyft_zarr(sample() / "agents" / "0", "abc"));
  EXPECT_FALSE(probe_lyft_zarr(testing::temp_dir(), ""));
  const auto spec = parse_lyft_zarr_spec(sample().string() + ":0");
  EXPECT_EQ(spec.path, sample());
  EXPECT_EQ(spec.scene, 0);
  EXPECT_FALSE(parse_lyft_zarr_spec(sample().string()).scene);
  EXPECT_HAS(error_of([] { parse_lyft_zarr_spec("/nope/x.zarr:a"); }), "scene index 'a'");
  EXPECT_HAS(error_of([] { load_lyft_zarr(sample().string() + ":1"); }), "scene 1 does not exist (1 scenes)");
  EXPECT_EQ(lyft_zarr_scene_count(sample()), 1);
}

TEST(LyftZarr, CurrentStepIsAnOption) {
  const Scenario s = load_lyft_zarr(sample().string(), {.current_step = 50}).at(0);
  EXPECT_EQ(s.current_step, 50);
}

// ---- damaged copies ----

TEST(LyftZarrDamage, MissingArrayIsNamed) {
  const fs::path d = copy_sample();
  fs::remove_all(d / "agents");
  EXPECT_HAS(error_of([&] { load_lyft_zarr(d.string()); }), "array 'agents' is missing");
  fs::remove(d / "frames" / ".zarray");
  EXPECT_HAS(error_of([&] { load_lyft_zarr(d.string()); }), "frames/.zarray: missing");
}

TEST(LyftZarrDamage, MissingChunkIsAnErrorNotZeros) {
  const fs::path d = copy_sample();
  fs::remove(d / "agents" / "1");
  const std::string msg = error_of([&] { load_lyft_zarr(d.string()); });
  EXPECT_HAS(msg, "agents/1: chunk file missing");
}

TEST(LyftZarrDamage, CorruptChunksAreNamed) {
  const fs::path d = copy_sample();
  const fs::path chunk = d / "frames" / "0";
  std::string bytes = testing::read_file(chunk);
  testing::write_file(chunk, bytes.substr(0, bytes.size() / 2));  // truncated
  EXPECT_HAS(error_of([&] { load_lyft_zarr(d.string()); }), "frames/0: not a valid blosc buffer");
  std::string bad_header = bytes;
  bad_header[4] ^= 0x40;  // uncompressed size in the blosc header
  testing::write_file(chunk, bad_header);
  EXPECT_HAS(error_of([&] { load_lyft_zarr(d.string()); }), "frames/0:");
  testing::write_file(chunk, "garbage, not blosc at all");
  EXPECT_HAS(error_of([&] { load_lyft_zarr(d.string()); }), "frames/0: not a valid blosc buffer");
}

TEST(LyftZarrDamage, BadMetadataIsNamed) {
  const fs::path d = copy_sample();
  testing::write_file(d / "scenes" / ".zarray", "{\"zarr_format\": 3}");
  EXPECT_HAS(error_of([&] { load_lyft_zarr(d.string()); }), "scenes/.zarray: zarr_format must be 2");
  testing::write_file(d / "scenes" / ".zarray", "{not json");
  EXPECT_HAS(error_of([&] { load_lyft_zarr(d.string()); }), "scenes/.zarray: not valid JSON");
}

// ---- tiny inline datasets (uncompressed chunks) for content errors ----

struct TinyAgent {
  double x, y;
  float len, wid, yaw, vx, vy;
  std::uint64_t id;
  int label;  // index with probability 1
};

void put(std::string& out, const void* p, std::size_t n) { out.append(static_cast<const char*>(p), n); }

// Writes an l5kit-shaped dataset: one scene over `frames`, agents listed per frame.
fs::path write_tiny(const std::vector<std::vector<TinyAgent>>& frames, double ego_dx = 1.0) {
  const fs::path root = testing::temp_dir() / "tiny.zarr";
  fs::create_directories(root);
  auto array = [&](const std::string& name, const std::string& dtype, std::int64_t n, const std::string& data) {
    fs::create_directories(root / name);
    testing::write_file(root / name / ".zarray",
                        "{\"zarr_format\": 2, \"shape\": [" + std::to_string(n) + "], \"chunks\": [" +
                            std::to_string(std::max<std::int64_t>(n, 1)) +
                            "], \"dtype\": " + dtype + ", \"compressor\": null, \"filters\": null, "
                            "\"order\": \"C\", \"fill_value\": null}");
    testing::write_file(root / name / "0", data);
  };
  std::string scenes;
  const std::int64_t interval[2] = {0, static_cast<std::int64_t>(frames.size())};
  put(scenes, interval, 16);
  array("scenes", R"([["frame_index_interval", "<i8", [2]]])", 1, scenes);
  std::string fr, ag;
  std::int64_t next = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const std::int64_t ts = 1'000'000'000 + static_cast<std::int64_t>(k) * 100'000'000;
    const std::int64_t ai[2] = {next, next + static_cast<std::int64_t>(frames[k].size())};
    next = ai[1];
    const double tr[3] = {ego_dx * static_cast<double>(k), 0.0, 0.0};
    const double rot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    put(fr, &ts, 8), put(fr, ai, 16), put(fr, tr, 24), put(fr, rot, 72);
    for (const auto& a : frames[k]) {
      const double c[2] = {a.x, a.y};
      const float e[3] = {a.len, a.wid, 1.5f};
      const float v[2] = {a.vx, a.vy};
      float lp[17] = {};
      lp[a.label] = 1.0f;
      put(ag, c, 16), put(ag, e, 12), put(ag, &a.yaw, 4), put(ag, v, 8), put(ag, &a.id, 8), put(ag, lp, 68);
    }
  }
  array("frames",
        R"([["timestamp", "<i8"], ["agent_index_interval", "<i8", [2]], ["ego_translation", "<f8", [3]], ["ego_rotation", "<f8", [3, 3]]])",
        static_cast<std::int64_t>(frames.size()), fr);
  array("agents",
        R"([["centroid", "<f8", [2]], ["extent", "<f4", [3]], ["yaw", "<f4"], ["velocity", "<f4", [2]], ["track_id", "<u8"], ["label_probabilities", "<f4", [17]]])",
        next, ag);
  return root;
}

TEST(LyftZarrTiny, TypesSizesAndEgo) {
  std::vector<std::vector<TinyAgent>> frames(12);
  for (int k = 0; k < 12; ++k) {
    frames[k].push_back({5.0 + k, 1.0, 4.0f + 0.1f * static_cast<float>(k % 3), 2.0f, 0.1f, 10, 0, 7, 3});  // car
    if (k >= 2) frames[k].push_back({0, 5.0, 0.5f, 0.5f, 1.0f, 0, 1, 9, 14});  // pedestrian
    if (k == 3) frames[k].push_back({9, 9, 1.8f, 0.6f, 0, 0, 0, 11, 12});      // cyclist, once
  }
  const Scenario s = load_lyft_zarr(write_tiny(frames).string()).at(0);
  ASSERT_EQ(s.tracks.size(), 4u);
  EXPECT_EQ(s.num_steps, 12);
  EXPECT_NEAR(s.dt_s, 0.1, 1e-12);
  const Track& ego = s.tracks[0];
  EXPECT_EQ(ego.id, kLyftEgoTrackId);
  EXPECT_NEAR(ego.velocity_mps[5].x, 10.0, 1e-9);  // 1 m per 0.1 s
  EXPECT_NEAR(ego.velocity_mps[0].x, 10.0, 1e-9);  // one-sided at the ends
  EXPECT_NEAR(ego.heading_rad[3], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(ego.length_m, kLyftEgoLengthM);
  const Track& car = s.tracks[s.find_track(7)];
  EXPECT_EQ(car.type, AgentType::kVehicle);
  EXPECT_FLOAT_EQ(static_cast<float>(car.length_m), 4.1f);  // median of 4.0/4.1/4.2
  EXPECT_TRUE(car.valid_over(0, 11));
  const Track& ped = s.tracks[s.find_track(9)];
  EXPECT_EQ(ped.type, AgentType::kPedestrian);
  EXPECT_FALSE(ped.valid_at(1));
  EXPECT_TRUE(ped.valid_at(2));
  EXPECT_FLOAT_EQ(static_cast<float>(ped.heading_rad[5]), 1.0f);
  const Track& cyc = s.tracks[s.find_track(11)];
  EXPECT_EQ(cyc.type, AgentType::kCyclist);
  EXPECT_EQ(std::count(cyc.valid.begin(), cyc.valid.end(), 1), 1);
  ASSERT_TRUE(cyc.goal_m);
  EXPECT_DOUBLE_EQ(cyc.goal_m->x, 9.0);
}

TEST(LyftZarrTiny, ContentErrorsNameRecordAndField) {
  std::vector<std::vector<TinyAgent>> dup(3);
  for (auto& f : dup) f.push_back({0, 0, 4, 2, 0, 0, 0, 5, 3});
  dup[1].push_back({1, 1, 4, 2, 0, 0, 0, 5, 3});
  EXPECT_HAS(error_of([&] { load_lyft_zarr(write_tiny(dup).string()); }),
             "agents record 2: track_id 5 appears twice in frame 1");

  std::vector<std::vector<TinyAgent>> nan(3);
  for (auto& f : nan) f.push_back({0, 0, 4, 2, 0, 0, 0, 5, 3});
  nan[2][0].yaw = std::nanf("");
  EXPECT_HAS(error_of([&] { load_lyft_zarr(write_tiny(nan).string()); }), "agents record 2 yaw is not finite");

  std::vector<std::vector<TinyAgent>> ok(3);
  const fs::path root = write_tiny(ok);
  // A scene whose frame interval points past the frames array.
  std::string scenes(16, '\0');
  const std::int64_t interval[2] = {0, 9};
  std::memcpy(scenes.data(), interval, 16);
  testing::write_file(root / "scenes" / "0", scenes);
  EXPECT_HAS(error_of([&] { load_lyft_zarr(root.string()); }), "frame_index_interval [0, 9)");
}

}  // namespace
}  // namespace imapsim
