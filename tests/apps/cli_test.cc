// End-to-end tests of the imapsim binary, as a user runs it.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "render/mp4_writer.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;

struct CliResult {
  int code = -1;
  std::string output;  // stdout and stderr
};

CliResult imapsim(const std::string& args) {
  const fs::path log = testing::temp_dir() / "output.txt";
  const std::string cmd = "cd '" + testing::source_dir().string() + "' && '" + IMAPSIM_BINARY + "' " + args +
                          " > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = testing::read_file(log);
  return r;
}

TEST(Cli, RunPrintsTheMetricsTableAndWritesJson) {
  const fs::path json = testing::temp_dir() / "m.json";
  const CliResult r = imapsim("run scenarios/default.yaml --metrics-json '" + json.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("ADE ego (m)"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(testing::read_file(json));
  for (const char* key : {"scenario", "steps", "agents", "ade_ego", "fde_ego", "ade_others", "fde_others",
                          "collisions", "offroad"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["scenario"], "default");
  EXPECT_EQ(j["steps"], 80);
  EXPECT_GE(j["agents"].get<int>(), 5);
  EXPECT_GT(j["ade_ego"].get<double>(), 0.0);  // the ego is driven by IDM, not replayed
}

TEST(Cli, RefusesToOverwriteWithoutForce) {
  const fs::path json = testing::temp_dir() / "m.json";
  testing::write_file(json, "mine");
  const CliResult r = imapsim("run scenarios/default.yaml --steps 3 --metrics-json '" + json.string() + "'");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("already exists"), std::string::npos) << r.output;
  EXPECT_EQ(testing::read_file(json), "mine");
  EXPECT_EQ(imapsim("run scenarios/default.yaml --steps 3 --force --quiet --metrics-json '" + json.string() + "'").code, 0);
  EXPECT_NE(testing::read_file(json), "mine");
}

TEST(Cli, TraceJsonFingerprintsEveryStepAndRepeatsBitForBit) {
  const fs::path a = testing::temp_dir() / "a.json", b = testing::temp_dir() / "b.json", c = testing::temp_dir() / "c.json";
  for (const fs::path& out : {a, b})
    ASSERT_EQ(imapsim("run scenarios/default.yaml --steps 6 --quiet --force --trace-json '" + out.string() + "'").code, 0);
  ASSERT_EQ(imapsim("run scenarios/default.yaml --steps 3 --quiet --force --trace-json '" + c.string() + "'").code, 0);
  const auto ja = nlohmann::json::parse(testing::read_file(a));
  ASSERT_EQ(ja.size(), 7u);  // the reset state and 6 steps
  EXPECT_EQ(ja[0]["step"], 10);
  EXPECT_EQ(ja[0]["result"], "");
  EXPECT_EQ(ja[6]["step"], 16);
  for (std::size_t k = 1; k < ja.size(); ++k) {
    EXPECT_EQ(ja[k]["state"].get<std::string>().size(), 16u);
    EXPECT_NE(ja[k]["state"], ja[k - 1]["state"]);  // the world moves
  }
  EXPECT_EQ(testing::read_file(a), testing::read_file(b));
  const auto jc = nlohmann::json::parse(testing::read_file(c));
  ASSERT_EQ(jc.size(), 4u);
  // A shorter run is a prefix: the same states, and the same results until its last step, which
  // truncates the agents there (end flags and reasons are part of the result).
  for (std::size_t k = 0; k < jc.size(); ++k) EXPECT_EQ(jc[k]["state"], ja[k]["state"]) << k;
  for (std::size_t k = 0; k + 1 < jc.size(); ++k) EXPECT_EQ(jc[k]["result"], ja[k]["result"]) << k;
  EXPECT_NE(jc[3]["result"], ja[3]["result"]);
}

TEST(Cli, DataFileLogReplaysEveryAgent) {
  const fs::path json = testing::temp_dir() / "m.json";
  const CliResult r = imapsim("run scenarios/womd/tfrecord-00132-of-00150_246.json.gz --steps 20 --quiet --metrics-json '" +
                        json.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(testing::read_file(json));
  EXPECT_EQ(j["agents"], 0);
  EXPECT_EQ(j["ade_ego"], 0.0);
  EXPECT_EQ(j["fde_others"], 0.0);
}

TEST(Cli, VideoHasOneFramePerState) {
  const fs::path video = testing::temp_dir() / "sub" / "ep.mp4";
  const CliResult r = imapsim("run scenarios/default.yaml --steps 12 --quiet --size 256x256 --video '" + video.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  const VideoInfo info = probe_video(video);
  EXPECT_EQ(info.frame_count, 13);
  EXPECT_EQ(info.width, 256);
  EXPECT_EQ(info.codec, "h264");
  EXPECT_NEAR(info.fps, 10.0, 1e-9);
}

TEST(Cli, ValidateReportsEachFileAndStopsAtABadOne) {
  const CliResult ok = imapsim("validate scenarios/womd/tfrecord-00132-of-00150_246.json.gz");
  ASSERT_EQ(ok.code, 0) << ok.output;
  EXPECT_NE(ok.output.find("steps 91"), std::string::npos) << ok.output;
  const fs::path bad = testing::write_file(testing::temp_dir() / "bad.json", R"({"name": "x", "objects": [)");
  const CliResult r = imapsim("validate '" + bad.string() + "'");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("bad.json"), std::string::npos) << r.output;
}

TEST(Cli, ConfigErrorsAreClearMessagesNotCrashes) {
  const fs::path yaml = testing::write_file(testing::temp_dir() / "s.yaml",
                                            "scene: " + (testing::source_dir() / "scenarios/womd/tfrecord-00132-of-00150_246.json.gz").string() +
                                                "\nagents: {ego: {controller: teleport}}\n");
  const CliResult r = imapsim("run '" + yaml.string() + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("teleport"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("idm"), std::string::npos) << r.output;  // lists the known controllers
  const CliResult missing = imapsim("run /nonexistent/scene.yaml");
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.output.find("/nonexistent/scene.yaml"), std::string::npos);
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* sub : {"run", "validate", "render", "train", "eval prediction", "eval sim-agents", "eval merge"}) {
    const CliResult r = imapsim(std::string(sub) + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << sub << ": " << r.output;
  }
}

}  // namespace
}  // namespace imapsim

namespace imapsim {
namespace {

TEST(Cli, ValidateSkipsCorruptTfRecordsOnlyWhenAsked) {
  std::string bytes = testing::read_file(testing::shared_data_dir() / "womd_tfrecord" / "val.tfrecord");
  bytes[12 + 100] ^= 0x5a;  // a data byte of record 0: its data CRC no longer matches
  const fs::path copy = testing::write_file(testing::temp_dir() / "damaged.tfrecord", bytes);
  const CliResult strict = imapsim("validate '" + copy.string() + "'");
  EXPECT_EQ(strict.code, 1);
  EXPECT_NE(strict.output.find("damaged.tfrecord"), std::string::npos) << strict.output;
  const CliResult lenient = imapsim("validate --skip-corrupt '" + copy.string() + "'");
  EXPECT_EQ(lenient.code, 0) << lenient.output;
  EXPECT_NE(lenient.output.find("skipped corrupt record"), std::string::npos) << lenient.output;
  EXPECT_NE(lenient.output.find("14 scene(s)"), std::string::npos) << lenient.output;
}

}  // namespace
}  // namespace imapsim

namespace imapsim {
namespace {

TEST(Cli, EvalPredictionPrintsTheTableAndWritesJson) {
  const fs::path json = testing::temp_dir() / "table.json";
  const CliResult r = imapsim("eval prediction --data scenarios/womd --rows cv,map --model map=/nonexistent/m.pt "
                              "--json '" + json.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("Const. velocity"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/m.pt not found"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(testing::read_file(json));
  ASSERT_EQ(j["rows"].size(), 2u);
  EXPECT_EQ(j["rows"][0]["model"], "cv");
  EXPECT_GT(j["rows"][0]["fde_others"].get<double>(), 0.0);
  EXPECT_TRUE(j["rows"][1]["fde_others"].is_null());
  // The JSON exists now: a second run refuses to overwrite it.
  const CliResult again = imapsim("eval prediction --data scenarios/womd --rows cv --json '" + json.string() + "'");
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.output.find("--force"), std::string::npos) << again.output;
}

TEST(Cli, EvalClosedLoopComparesControllersOnTheEmbeddedScene) {
  const fs::path json = testing::temp_dir() / "closed_loop.json";
  const CliResult r = imapsim("eval closed-loop --data scenarios/womd --model models/imap_map.pt --steps 20 --json '" +
                              json.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* row : {"imap", "idm", "constant_velocity"}) EXPECT_NE(r.output.find(row), std::string::npos) << row;
  const auto j = nlohmann::json::parse(testing::read_file(json));
  ASSERT_EQ(j["rows"].size(), 3u);
  for (const auto& row : j["rows"]) {
    EXPECT_GT(row["vehicles"].get<int>(), 1) << row;
    EXPECT_GE(row["ade_m"].get<double>(), 0.0);
  }
  EXPECT_EQ(j["scenes_read"], 3);
  EXPECT_EQ(j["scenes_used"], 2);  // tfrecord-00000-of-00150_78 is a test-split scene: no future
  const CliResult no_model = imapsim("eval closed-loop --data scenarios/womd --steps 5");
  EXPECT_EQ(no_model.code, 1);
  EXPECT_NE(no_model.output.find("--model"), std::string::npos) << no_model.output;
}

TEST(Cli, BenchReactivityTracesTheFollowerBehindItsBrakingLeader) {
  const fs::path json = testing::temp_dir() / "react.json";
  const CliResult r = imapsim("bench reactivity --data scenarios/womd --followers idm,constant_velocity --steps 40 --trace "
                              "--json '" + json.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(testing::read_file(json));
  ASSERT_GT(j["pairs"].get<int>(), 0);
  for (const auto& row : j["pair_results"]) {
    const auto& idm = row["idm"]["trace"];
    ASSERT_EQ(idm["speed_mps"].size(), 41u) << row["scene"];  // the reset state and 40 steps
    ASSERT_EQ(idm["gap_m"].size(), 41u);
    const double gap0 = idm["gap_m"][0].get<double>();
    EXPECT_GT(gap0, 0.0);  // 5-30 m between centres: the boxes do not touch
    EXPECT_NEAR(idm["speed_mps"][0].get<double>(), row["follower_speed_mps"].get<double>(), 1e-6);
    // The IDM follower brakes behind the braking leader; constant velocity keeps its speed.
    EXPECT_LT(idm["speed_mps"][40].get<double>(), idm["speed_mps"][0].get<double>() - 1.0) << row["scene"];
    const auto& cv = row["constant_velocity"]["trace"]["speed_mps"];
    EXPECT_NEAR(cv[40].get<double>(), cv[0].get<double>(), 1e-6);
  }
  EXPECT_EQ(j["centre"], "follower");
  // Centred on the braking leader, the follower is one of the others: IDM still brakes behind it.
  const fs::path on_leader = testing::temp_dir() / "react_leader.json";
  ASSERT_EQ(imapsim("bench reactivity --data scenarios/womd --followers idm --steps 40 --trace --centre leader --json '" +
                    on_leader.string() + "'").code, 0);
  const auto jl = nlohmann::json::parse(testing::read_file(on_leader));
  EXPECT_EQ(jl["centre"], "leader");
  ASSERT_EQ(jl["pairs"], j["pairs"]);
  for (const auto& row : jl["pair_results"]) {
    const auto& v = row["idm"]["trace"]["speed_mps"];
    EXPECT_LT(v[40].get<double>(), v[0].get<double>() - 1.0) << row["scene"];
    EXPECT_FALSE(row["idm"]["rear_end"].get<bool>()) << row["scene"];
  }
  EXPECT_NE(imapsim("bench reactivity --data scenarios/womd --followers idm --centre ego").code, 0);
  // Without --trace the rows carry no trace.
  ASSERT_EQ(imapsim("bench reactivity --data scenarios/womd --followers idm --steps 40 --force --json '" +
                    json.string() + "'").code, 0);
  const auto plain = nlohmann::json::parse(testing::read_file(json));
  EXPECT_FALSE(plain["pair_results"][0]["idm"].contains("trace"));
}

TEST(Cli, EvalSimAgentsShardsMergeIntoTheWholeTable) {
  // The embedded scenes, with a sampled IMAP row: two shards merged print the unsharded table.
  const fs::path dir = testing::temp_dir();
  const std::string common = "eval sim-agents --data scenarios/womd --controllers log_replay,idm,imap_sample "
                             "--rollouts 4 --threads 2";
  const CliResult whole = imapsim(common + " --json '" + (dir / "whole.json").string() + "' --png '" +
                                  (dir / "whole.png").string() + "'");
  ASSERT_EQ(whole.code, 0) << whole.output;
  EXPECT_NE(whole.output.find("imap_sample (imap_map)"), std::string::npos) << whole.output;
  EXPECT_NE(whole.output.find("skipped 1: the log has 11 steps"), std::string::npos) << whole.output;
  EXPECT_TRUE(fs::exists(dir / "whole.png"));
  for (int i = 0; i < 2; ++i) {
    const CliResult part = imapsim(common + " --shard " + std::to_string(i) + "/2 --json '" +
                                   (dir / ("part" + std::to_string(i) + ".json")).string() + "'");
    ASSERT_EQ(part.code, 0) << part.output;
  }
  const CliResult merged = imapsim("eval merge '" + (dir / "part0.json").string() + "' '" +
                                   (dir / "part1.json").string() + "' --json '" + (dir / "merged.json").string() + "'");
  ASSERT_EQ(merged.code, 0) << merged.output;
  const auto a = nlohmann::json::parse(testing::read_file(dir / "whole.json"));
  const auto b = nlohmann::json::parse(testing::read_file(dir / "merged.json"));
  EXPECT_EQ(a["table"].dump(), b["table"].dump());
  const auto& rows = a["table"]["rows"];
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_GT(rows[0]["metametric"]["mean"].get<double>(), rows[1]["metametric"]["mean"].get<double>());  // the log beats IDM
  EXPECT_EQ(a["rows"][2]["rollouts_run"].get<int>(), 4 * 2);  // sampled: 4 rollouts on each of the 2 scored scenes
  // Bad input: a shard that is not one, a file that is not a report, an existing output.
  const CliResult bad_shard = imapsim(common + " --shard 2/2");
  EXPECT_EQ(bad_shard.code, 1);
  EXPECT_NE(bad_shard.output.find("--shard"), std::string::npos) << bad_shard.output;
  testing::write_file(dir / "other.json", "{\"rows\": []}");
  const CliResult not_report = imapsim("eval merge '" + (dir / "other.json").string() + "'");
  EXPECT_EQ(not_report.code, 1);
  EXPECT_NE(not_report.output.find("not a sim-agents report"), std::string::npos) << not_report.output;
  const CliResult exists = imapsim(common + " --json '" + (dir / "whole.json").string() + "'");
  EXPECT_EQ(exists.code, 1);
}

TEST(Cli, EvalPredictionRejectsUnknownRowsAndBadOverrides) {
  const CliResult row = imapsim("eval prediction --data scenarios/womd --rows cv,bogus");
  EXPECT_EQ(row.code, 1);
  EXPECT_NE(row.output.find("bogus"), std::string::npos) << row.output;
  const CliResult over = imapsim("eval prediction --data scenarios/womd --model map");
  EXPECT_EQ(over.code, 1);
  EXPECT_NE(over.output.find("KEY=PATH"), std::string::npos) << over.output;
  const CliResult data = imapsim("eval prediction --data /nonexistent/scenes");
  EXPECT_EQ(data.code, 1);
  EXPECT_NE(data.output.find("/nonexistent/scenes"), std::string::npos) << data.output;
}

TEST(Cli, LaneChangeRunsTheIlfPlannerAndDrawsItsPlan) {
  // The README's main job, shortened: the ILF-MPC ego among IMAP agents, with its video.
  const fs::path json = testing::temp_dir() / "lane.json";
  const fs::path video = testing::temp_dir() / "lane.mp4";
  const CliResult r = imapsim("run scenarios/lane_change.yaml --steps 4 --force --quiet --size 256x256 --metrics-json '" + json.string() +
                              "' --video '" + video.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(testing::read_file(json));
  EXPECT_EQ(j["scenario"], "lane_change");
  EXPECT_EQ(j["steps"], 4);
  EXPECT_GT(j["ade_ego"].get<double>(), 0.0);  // the ego is planned, not replayed
  EXPECT_EQ(probe_video(video).frame_count, 5);
}

TEST(Cli, EvalPlanningOnSeveralThreadsGivesTheSameEpisodes) {
  // ibr and cv against an IMAP world (LibTorch on both threads) and IDM, 2 seeds: 8 episodes.
  const std::string args = "eval planning scenarios/lane_change.yaml --planners cv,ibr --worlds imap,idm --seeds 2 "
                           "--steps 4 --set samples=16 --set iterations=3 --json '";
  const fs::path one = testing::temp_dir() / "one.json", two = testing::temp_dir() / "two.json";
  const CliResult a = imapsim(args + one.string() + "'");
  ASSERT_EQ(a.code, 0) << a.output;
  const CliResult b = imapsim(args + two.string() + "' --jobs 2");
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_NE(b.output.find("[8/8, ETA 0 s]"), std::string::npos) << b.output;
  auto strip = [](nlohmann::json j) {  // everything but the measured times
    for (auto& r : j["rows"]) r.erase("plan_time_median_s"), r.erase("plan_time_p95_s");
    for (auto& e : j["episodes"]) e.erase("plan_time_median_s"), e.erase("wall_s");
    return j.dump();
  };
  EXPECT_EQ(strip(nlohmann::json::parse(testing::read_file(two))), strip(nlohmann::json::parse(testing::read_file(one))));
}

TEST(Cli, EvalPlanningResumesAnInterruptedRunFromItsEpisodeJournal) {
  const std::string args = "eval planning scenarios/lane_change.yaml scenarios/adversarial_stop.yaml --planners cv,ibr "
                           "--worlds idm,log --steps 4 --set samples=16 --set iterations=3";
  const fs::path journal = testing::temp_dir() / "episodes.jsonl", cut = testing::temp_dir() / "cut.jsonl";
  const fs::path whole = testing::temp_dir() / "whole.json", resumed = testing::temp_dir() / "resumed.json";
  const CliResult a = imapsim(args + " --force --episodes '" + journal.string() + "' --json '" + whole.string() + "'");
  ASSERT_EQ(a.code, 0) << a.output;
  // A header and 12 episodes (2 scenarios x 2 planners x 2 worlds, the adversarial one twice).
  const std::string text = testing::read_file(journal);
  std::vector<std::size_t> ends;
  for (std::size_t k = 0; k < text.size(); ++k)
    if (text[k] == '\n') ends.push_back(k + 1);
  ASSERT_EQ(ends.size(), 13u);
  // Interrupted after 4 episodes, in the middle of writing the 5th.
  {
    std::ofstream out(cut, std::ios::binary | std::ios::trunc);
    out << text.substr(0, ends[4]) << text.substr(ends[4], 40);
  }
  const CliResult b = imapsim(args + " --resume --episodes '" + cut.string() + "' --json '" + resumed.string() + "'");
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_NE(b.output.find("dropping the unfinished last line"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("4 of 12 episodes already finished"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("[12/12, ETA 0 s]"), std::string::npos) << b.output;
  EXPECT_EQ(b.output.find("[4/12"), std::string::npos) << "a finished episode ran again:\n" << b.output;
  auto strip = [](nlohmann::json j) {  // everything but the measured times
    for (auto& r : j["rows"]) r.erase("plan_time_median_s"), r.erase("plan_time_p95_s");
    for (auto& e : j["episodes"]) e.erase("plan_time_median_s"), e.erase("wall_s");
    return j.dump();
  };
  EXPECT_EQ(strip(nlohmann::json::parse(testing::read_file(resumed))),
            strip(nlohmann::json::parse(testing::read_file(whole))));
  // The completed journal holds every episode once: resuming it runs nothing.
  const CliResult again = imapsim(args + " --resume --episodes '" + cut.string() + "'");
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("12 of 12 episodes already finished"), std::string::npos) << again.output;
  // Another run's settings are refused, naming what differs; nothing is overwritten unasked.
  const CliResult other = imapsim(args + " --seeds 2 --resume --episodes '" + cut.string() + "'");
  EXPECT_EQ(other.code, 1);
  EXPECT_NE(other.output.find("seeds differ"), std::string::npos) << other.output;
  const CliResult fresh = imapsim(args + " --episodes '" + cut.string() + "'");
  EXPECT_EQ(fresh.code, 1);
  EXPECT_NE(fresh.output.find("--resume continues its run"), std::string::npos) << fresh.output;
  // A second run on a journal in use (its lock held, here by this test) is refused.
  {
    const int fd = ::open(cut.c_str(), O_RDONLY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    const CliResult busy = imapsim(args + " --resume --episodes '" + cut.string() + "'");
    ::close(fd);
    EXPECT_EQ(busy.code, 1);
    EXPECT_NE(busy.output.find("another imapsim run is writing this episode journal"), std::string::npos)
        << busy.output;
  }
  const CliResult lone = imapsim(args + " --resume");
  EXPECT_EQ(lone.code, 1);
  EXPECT_NE(lone.output.find("--resume needs --episodes"), std::string::npos) << lone.output;
}

TEST(Cli, EvalPlanningPrintsOneRowPerPlannerAndWorld) {
  const fs::path json = testing::temp_dir() / "planning.json";
  const fs::path png = testing::temp_dir() / "convergence.png";
  const CliResult r = imapsim("eval planning scenarios/lane_change.yaml --planners cv,ibr --worlds log,idm --steps 4 "
                              "--set samples=16 --set iterations=3 --force --json '" + json.string() +
                              "' --convergence-png '" + png.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("plan s p50/95"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(testing::read_file(json));
  ASSERT_EQ(j["rows"].size(), 4u);
  EXPECT_EQ(j["rows"][0]["planner"], "cv");
  EXPECT_EQ(j["rows"][0]["world"], "log");
  EXPECT_EQ(j["rows"][3]["planner"], "ibr");
  EXPECT_EQ(j["rows"][3]["world"], "idm");
  for (const auto& row : j["rows"]) {
    EXPECT_EQ(row["episodes"], 1);
    EXPECT_GT(row["plan_time_median_s"].get<double>(), 0.0);
    EXPECT_EQ(row["plans"], 2);  // replan_every 2 over 4 steps
  }
  ASSERT_EQ(j["episodes"].size(), 4u);
  EXPECT_EQ(j["episodes"][0]["task"], "lane_change");
  EXPECT_TRUE(fs::exists(png));
  const CliResult bad = imapsim("eval planning scenarios/lane_change.yaml --planners oracle --steps 2");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.output.find("oracle"), std::string::npos) << bad.output;
  const CliResult not_planner = imapsim("eval planning scenarios/default.yaml --steps 2");
  EXPECT_EQ(not_planner.code, 1);
  EXPECT_NE(not_planner.output.find("agents.ego must be a planner"), std::string::npos) << not_planner.output;
}


}  // namespace
}  // namespace imapsim
