// Several imapsim processes as one (learning/distributed.h), on loopback, as a user runs them:
// two training ranks end with the parameters of one process computing the same gradient slices,
// the sim-agents table split over two ranks equals the one-process table, and a rank that dies,
// never joins, or was started with other settings makes the others stop with a clear error.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <nlohmann/json.hpp>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "agents/imap/model_io.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;

// A port nobody listens on now (the kernel's pick for a socket bound to port 0).
int free_port() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  close(s);
  return ntohs(a.sin_port);
}

std::string binary_in_source_dir(const std::string& args) {
  return "cd '" + testing::source_dir().string() + "' && OPENBLAS_NUM_THREADS=1 '" + IMAPSIM_BINARY + "' " + args;
}

// Runs in the background; returns the shell's pid file, the log is `log`.
fs::path start(const std::string& args, const fs::path& log) {
  const fs::path pid = log.string() + ".pid";
  std::ostringstream cmd;
  cmd << "(" << binary_in_source_dir(args) << " > '" << log.string() << "' 2>&1; echo $? > '" << log.string()
      << ".rc') & echo $! > '" << pid.string() << "'";
  EXPECT_EQ(std::system(cmd.str().c_str()), 0);
  return pid;
}

// Waits for a background run to finish (its .rc file), at most `seconds`; returns its exit code
// or -1 on a time-out.
int wait_for(const fs::path& log, double seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path rc = log.string() + ".rc";
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    if (fs::exists(rc) && fs::file_size(rc) > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      return std::stoi(testing::read_file(rc));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return -1;
}

int run(const std::string& args, const fs::path& log) {
  const int status = std::system((binary_in_source_dir(args) + " > '" + log.string() + "' 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string kTrain =
    "train --model imap --variant map --data scenarios/womd --val scenarios/womd --seed 3 --epochs 2 "
    "--steps-per-epoch 3 --batch-size 8";

// A rank's options, with its time-out in seconds.
std::string rank_args(int rank, int world, int port, int timeout = 60) {
  return " --dist-timeout " + std::to_string(timeout) + " --world-size " + std::to_string(world) + " --rank " + std::to_string(rank) + " --master 127.0.0.1:" +
         std::to_string(port);
}

// kTrain with one option's value changed.
std::string with(std::string args, const std::string& from, const std::string& to) {
  return args.replace(args.find(from), from.size(), to);
}

double max_parameter_difference(const fs::path& a, const fs::path& b) {
  auto ma = imap::load_model(a), mb = imap::load_model(b);
  const auto pa = ma.net->parameters(), pb = mb.net->parameters();
  EXPECT_EQ(pa.size(), pb.size());
  double d = 0.0;
  for (std::size_t i = 0; i < pa.size() && i < pb.size(); ++i) d = std::max(d, (pa[i] - pb[i]).abs().max().item<double>());
  return d;
}

// Not distributed, but the same binary and helpers: the training options that shape a run reach
// the model file (its window and its training record).
TEST(TrainCli, HorizonAndInitReachTheModel) {
  const fs::path dir = testing::temp_dir();
  const std::string base = with(kTrain, "--epochs 2", "--epochs 1");
  ASSERT_EQ(run(base + " --horizon 20 --out '" + (dir / "a.pt").string() + "'", dir / "a.log"), 0)
      << testing::read_file(dir / "a.log");
  const auto a = imap::load_model(dir / "a.pt");
  EXPECT_EQ(a.window.horizon, 20);
  ASSERT_EQ(run(base + " --horizon 20 --init '" + (dir / "a.pt").string() + "' --out '" + (dir / "b.pt").string() + "'",
                dir / "b.log"),
            0)
      << testing::read_file(dir / "b.log");
  const auto record = nlohmann::json::parse(imap::load_model(dir / "b.pt").record_json);
  EXPECT_EQ(record.at("init").get<std::string>(), (dir / "a.pt").string());
  EXPECT_EQ(run(with(base, "--model imap", "--model sampp") + " --init '" + (dir / "a.pt").string() + "' --out '" + (dir / "c.pt").string() + "'",
                dir / "c.log"),
            1);
  EXPECT_NE(testing::read_file(dir / "c.log").find("--init is for --model imap"), std::string::npos);
}

TEST(Distributed, TwoTrainingRanksEqualOneProcessOnTheSameSlices) {
  const fs::path dir = testing::temp_dir();
  const int port = free_port();
  const fs::path log0 = dir / "rank0.log", log1 = dir / "rank1.log";
  start(kTrain + " --out '" + (dir / "ranks.pt").string() + "'" + rank_args(1, 2, port), log1);
  const int rc0 = run(kTrain + " --out '" + (dir / "ranks.pt").string() + "'" + rank_args(0, 2, port), log0);
  ASSERT_EQ(rc0, 0) << testing::read_file(log0);
  ASSERT_EQ(wait_for(log1, 60), 0) << testing::read_file(log1);
  EXPECT_EQ(testing::read_file(log1).find("epoch 1/2"), std::string::npos);  // rank 0 alone reports and writes
  ASSERT_EQ(run(kTrain + " --grad-shards 2 --out '" + (dir / "one.pt").string() + "'", dir / "one.log"), 0)
      << testing::read_file(dir / "one.log");
  const double diff = max_parameter_difference(dir / "ranks.pt", dir / "one.pt");
  EXPECT_LT(diff, 1e-5);
  // The slices matter: one process on the whole batch (grad-shards 1) ends elsewhere.
  ASSERT_EQ(run(kTrain + " --out '" + (dir / "whole.pt").string() + "'", dir / "whole.log"), 0);
  EXPECT_GT(max_parameter_difference(dir / "ranks.pt", dir / "whole.pt"), 1e-5);
  EXPECT_NE(testing::read_file(log0).find("windows/s (2 ranks)"), std::string::npos) << testing::read_file(log0);
}

TEST(Distributed, SimAgentsOverTwoRanksEqualsOneProcess) {
  const fs::path dir = testing::temp_dir();
  const int port = free_port();
  const std::string args = "eval sim-agents --data scenarios/womd --controllers log_replay,idm --threads 1";
  start(args + rank_args(1, 2, port), dir / "rank1.log");
  ASSERT_EQ(run(args + rank_args(0, 2, port) + " --json '" + (dir / "ranks.json").string() + "'", dir / "rank0.log"), 0)
      << testing::read_file(dir / "rank0.log");
  ASSERT_EQ(wait_for(dir / "rank1.log", 60), 0) << testing::read_file(dir / "rank1.log");
  ASSERT_EQ(run(args + " --json '" + (dir / "one.json").string() + "'", dir / "one.log"), 0);
  const auto a = nlohmann::json::parse(testing::read_file(dir / "ranks.json"));
  const auto b = nlohmann::json::parse(testing::read_file(dir / "one.json"));
  EXPECT_EQ(a["table"].dump(), b["table"].dump());
  EXPECT_EQ(a["scenes"].dump(), b["scenes"].dump());
}

// Runs `args` on two ranks and on one process; returns (rank 0's stdout, the process's stdout).
std::pair<std::string, std::string> two_ranks_and_one(const std::string& args, const fs::path& dir) {
  const int port = free_port();
  start(args + rank_args(1, 2, port), dir / "rank1.log");
  const int rc0 = std::system((binary_in_source_dir(args + rank_args(0, 2, port)) + " > '" + (dir / "rank0.txt").string() +
                               "' 2> '" + (dir / "rank0.err").string() + "'").c_str());
  EXPECT_EQ(rc0, 0) << testing::read_file(dir / "rank0.err");
  EXPECT_EQ(wait_for(dir / "rank1.log", 60), 0) << testing::read_file(dir / "rank1.log");
  const int rc = std::system((binary_in_source_dir(args) + " > '" + (dir / "one.txt").string() + "' 2> /dev/null").c_str());
  EXPECT_EQ(rc, 0);
  return {testing::read_file(dir / "rank0.txt"), testing::read_file(dir / "one.txt")};
}

TEST(Distributed, ThePredictionTableOverTwoRanksEqualsOneProcess) {
  const auto [ranks, one] =
      two_ranks_and_one("eval prediction --data scenarios/womd --rows cv,no_interact,map", testing::temp_dir());
  EXPECT_NE(one.find("+Map"), std::string::npos) << one;
  EXPECT_EQ(ranks, one);
}

TEST(Distributed, ThePlannerTableOverTwoRanksEqualsOneProcess) {
  const fs::path dir = testing::temp_dir();
  const std::string args = "eval planning scenarios/lane_change.yaml --planners cv,log --worlds idm,log --seeds 2 --steps 8";
  const int port = free_port();
  start(args + rank_args(1, 2, port), dir / "rank1.log");
  ASSERT_EQ(run(args + " --json '" + (dir / "ranks.json").string() + "'" + rank_args(0, 2, port), dir / "rank0.log"), 0)
      << testing::read_file(dir / "rank0.log");
  ASSERT_EQ(wait_for(dir / "rank1.log", 60), 0) << testing::read_file(dir / "rank1.log");
  ASSERT_EQ(run(args + " --json '" + (dir / "one.json").string() + "'", dir / "one.log"), 0);
  // Everything but the measured times.
  auto strip = [](nlohmann::json j) {
    for (auto& r : j["rows"]) r.erase("plan_time_median_s"), r.erase("plan_time_p95_s");
    for (auto& e : j["episodes"]) e.erase("plan_time_median_s"), e.erase("wall_s");
    return j.dump();
  };
  const auto one = nlohmann::json::parse(testing::read_file(dir / "one.json"));
  ASSERT_EQ(one["episodes"].size(), 8u);
  EXPECT_EQ(strip(nlohmann::json::parse(testing::read_file(dir / "ranks.json"))), strip(one));
}

TEST(Distributed, ARankThatNeverJoinsIsAnErrorWithinTheTimeout) {
  const fs::path dir = testing::temp_dir();
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = run(kTrain + " --out '" + (dir / "m.pt").string() + "'" + rank_args(0, 2, free_port(), 3),
                     dir / "rank0.log");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rc, 1);
  EXPECT_LT(seconds, 30.0);
  EXPECT_NE(testing::read_file(dir / "rank0.log").find("rank 1 did not join within 3 s"), std::string::npos)
      << testing::read_file(dir / "rank0.log");
}

TEST(Distributed, AKilledRankStopsTheOthersWithAnError) {
  const fs::path dir = testing::temp_dir();
  const int port = free_port();
  const std::string longer = with(kTrain, "--steps-per-epoch 3", "--steps-per-epoch 400");
  const fs::path log0 = dir / "rank0.log", log1 = dir / "rank1.log";
  start(longer + " --out '" + (dir / "m.pt").string() + "'" + rank_args(0, 2, port, 20), log0);
  start(longer + " --out '" + (dir / "m.pt").string() + "'" + rank_args(1, 2, port, 20), log1);
  // Let both join and train a little, then kill rank 1 (found by its unique arguments).
  auto text = [](const fs::path& p) { return fs::exists(p) ? testing::read_file(p) : std::string(); };
  for (int i = 0; i < 200 && text(log1).find("train:") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  EXPECT_EQ(std::system(("pkill -9 -f -- '[r]ank 1 --master 127.0.0.1:" + std::to_string(port) + "'").c_str()), 0);
  const auto t0 = std::chrono::steady_clock::now();
  const int rc0 = wait_for(log0, 60);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rc0, 1) << testing::read_file(log0);
  EXPECT_LT(seconds, 30.0);
  EXPECT_NE(testing::read_file(log0).find("lost another rank"), std::string::npos) << testing::read_file(log0);
}

TEST(Distributed, MismatchedSettingsAndABusyPortAreClearErrors) {
  const fs::path dir = testing::temp_dir();
  int port = free_port();
  // Rank 1 believes in three ranks.
  start(kTrain + " --out '" + (dir / "a.pt").string() + "'" + rank_args(1, 3, port, 10), dir / "r1.log");
  EXPECT_EQ(run(kTrain + " --out '" + (dir / "a.pt").string() + "'" + rank_args(0, 2, port, 10), dir / "r0.log"), 1);
  EXPECT_NE(testing::read_file(dir / "r0.log").find("was started with world size 3"), std::string::npos)
      << testing::read_file(dir / "r0.log");
  wait_for(dir / "r1.log", 30);
  // Another seed on rank 1.
  port = free_port();
  start(with(kTrain, "--seed 3", "--seed 4") + " --out '" + (dir / "b.pt").string() + "'" + rank_args(1, 2, port, 10), dir / "s1.log");
  EXPECT_EQ(run(kTrain + " --out '" + (dir / "b.pt").string() + "'" + rank_args(0, 2, port, 10), dir / "s0.log"), 1);
  EXPECT_NE(testing::read_file(dir / "s0.log").find("other settings"), std::string::npos) << testing::read_file(dir / "s0.log");
  wait_for(dir / "s1.log", 30);
  // A port already in use.
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ASSERT_EQ(bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(listen(s, 1), 0);
  socklen_t n = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  const int busy = ntohs(a.sin_port);
  EXPECT_EQ(run(kTrain + " --out '" + (dir / "c.pt").string() + "'" + rank_args(0, 2, busy, 5), dir / "p.log"), 1);
  EXPECT_NE(testing::read_file(dir / "p.log").find("cannot listen at 127.0.0.1:" + std::to_string(busy)), std::string::npos)
      << testing::read_file(dir / "p.log");
  close(s);
  // Bad values never reach the network.
  EXPECT_EQ(run(kTrain + " --out '" + (dir / "d.pt").string() + "' --world-size 2 --rank 2", dir / "bad.log"), 1);
  EXPECT_NE(testing::read_file(dir / "bad.log").find("rank 2 is outside [0, 2)"), std::string::npos)
      << testing::read_file(dir / "bad.log");
}

}  // namespace
}  // namespace imapsim
