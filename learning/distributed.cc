#include "learning/distributed.h"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>
#include <cstdlib>
#include <iostream>

#include "env/core/error.h"

namespace imapsim::learning {

namespace {

std::optional<std::string> env(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return std::nullopt;
  return std::string(v);
}

int parse_int(const std::string& text, const std::string& what) {
  try {
    std::size_t used = 0;
    const int v = std::stoi(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  IMAPSIM_FAIL(what, " '", text, "' is not a whole number");
}

std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }
std::string text(const std::vector<std::uint8_t>& b) { return {b.begin(), b.end()}; }

bool is_loopback(const std::string& host) { return host == "localhost" || host.rfind("127.", 0) == 0; }

}  // namespace

DistributedConfig distributed_config(std::optional<int> world_size, std::optional<int> rank,
                                     std::optional<std::string> master, std::optional<double> timeout_s) {
  DistributedConfig c;
  if (!world_size)
    if (auto v = env("WORLD_SIZE")) world_size = parse_int(*v, "WORLD_SIZE");
  if (!rank)
    if (auto v = env("RANK")) rank = parse_int(*v, "RANK");
  c.world_size = world_size.value_or(1);
  c.rank = rank.value_or(0);
  if (master) {
    const auto colon = master->rfind(':');
    if (colon == std::string::npos || colon == 0)
      IMAPSIM_FAIL("--master '", *master, "': expected HOST:PORT, e.g. 10.0.0.1:29500");
    c.master_addr = master->substr(0, colon);
    c.master_port = parse_int(master->substr(colon + 1), "--master port");
  } else {
    if (auto v = env("MASTER_ADDR")) c.master_addr = *v;
    if (auto v = env("MASTER_PORT")) c.master_port = parse_int(*v, "MASTER_PORT");
  }
  if (timeout_s) c.timeout_s = *timeout_s;
  if (c.world_size < 1) IMAPSIM_FAIL("world size ", c.world_size, " must be at least 1");
  if (c.rank < 0 || c.rank >= c.world_size)
    IMAPSIM_FAIL("rank ", c.rank, " is outside [0, ", c.world_size, ") for world size ", c.world_size);
  if (c.master_port < 1 || c.master_port > 65535) IMAPSIM_FAIL("master port ", c.master_port, " is outside 1..65535");
  if (!(c.timeout_s > 0)) IMAPSIM_FAIL("distributed timeout ", c.timeout_s, " s must be positive");
  return c;
}

struct ProcessGroup::Impl {
  DistributedConfig config;
  std::string where;  // "rank R of W (master HOST:PORT)" for messages
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
};

ProcessGroup::ProcessGroup(const DistributedConfig& c, const std::string& fingerprint) : impl_(std::make_unique<Impl>()) {
  impl_->config = c;
  const std::string master = c.master_addr + ":" + std::to_string(c.master_port);
  impl_->where = "rank " + std::to_string(c.rank) + " of " + std::to_string(c.world_size) + " (master " + master + ")";
  const auto timeout = std::chrono::milliseconds(static_cast<long>(c.timeout_s * 1000));
  c10d::TCPStoreOptions opts;
  opts.port = static_cast<std::uint16_t>(c.master_port);
  opts.isServer = c.rank == 0;
  opts.numWorkers = c.world_size;
  opts.waitWorkers = false;  // the handshake below waits, with messages that name the missing ranks
  opts.timeout = timeout;
  try {
    impl_->store = c10::make_intrusive<c10d::TCPStore>(c.master_addr, opts);
  } catch (const std::exception& e) {
    if (c.rank == 0)
      IMAPSIM_FAIL(impl_->where, ": cannot listen at ", master, " (is the port in use, or the address not this machine's?): ",
                   e.what());
    IMAPSIM_FAIL(impl_->where, ": cannot reach the master at ", master, " within ", c.timeout_s, " s: ", e.what());
  }
  // Handshake: every rank publishes its world size and settings, then reads everyone's.
  const std::string mine = std::to_string(c.world_size) + "\n" + fingerprint;
  impl_->store->set("imapsim/join/" + std::to_string(c.rank), bytes(mine));
  for (int r = 0; r < c.world_size; ++r) {
    std::string theirs;
    try {
      impl_->store->wait({"imapsim/join/" + std::to_string(r)}, timeout);
      theirs = text(impl_->store->get("imapsim/join/" + std::to_string(r)));
    } catch (const std::exception&) {
      IMAPSIM_FAIL(impl_->where, ": rank ", r, " did not join within ", c.timeout_s, " s (start every rank with --world-size ",
                   c.world_size, " and the same --master)");
    }
    const std::string their_world = theirs.substr(0, theirs.find('\n'));
    if (their_world != std::to_string(c.world_size))
      IMAPSIM_FAIL(impl_->where, ": rank ", r, " was started with world size ", their_world, ", this rank with ", c.world_size);
    if (theirs != mine)
      IMAPSIM_FAIL(impl_->where, ": rank ", r, " was started with other settings than this rank; they must agree:\n  rank ", r,
                   ": ", theirs.substr(theirs.find('\n') + 1), "\n  rank ", c.rank, ": ", fingerprint);
  }
  auto options = c10d::ProcessGroupGloo::Options::create(timeout);
  // Loopback runs use 127.0.0.1; across machines Gloo binds the interface named by
  // GLOO_SOCKET_IFNAME, else the address this host's name resolves to.
  if (is_loopback(c.master_addr))
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
  else if (auto ifname = env("GLOO_SOCKET_IFNAME"))
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(*ifname));
  else
    options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
  try {
    impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, c.rank, c.world_size, options);
  } catch (const std::exception& e) {
    IMAPSIM_FAIL(impl_->where, ": cannot connect the ranks' Gloo group: ", e.what());
  }
  std::cerr << impl_->where << " joined\n";
}

ProcessGroup::~ProcessGroup() = default;

int ProcessGroup::rank() const { return impl_->config.rank; }
int ProcessGroup::world_size() const { return impl_->config.world_size; }

void ProcessGroup::allreduce_sum(torch::Tensor& tensor, const std::string& what) {
  std::vector<at::Tensor> tensors{tensor};
  try {
    impl_->group->allreduce(tensors)->wait();
  } catch (const std::exception& e) {
    IMAPSIM_FAIL(impl_->where, ": lost another rank during ", what, " (it stopped, or did not answer within ",
                 impl_->config.timeout_s, " s): ", e.what());
  }
}

std::vector<std::string> ProcessGroup::gather_at_root(const std::string& key, const std::string& mine) {
  const std::string prefix = "imapsim/gather/" + key + "/";
  impl_->store->set(prefix + std::to_string(rank()), bytes(mine));
  std::vector<std::string> out;
  if (rank() != 0) return out;
  const auto timeout = std::chrono::milliseconds(static_cast<long>(impl_->config.timeout_s * 1000));
  for (int r = 0; r < world_size(); ++r) {
    try {
      impl_->store->wait({prefix + std::to_string(r)}, timeout);
      out.push_back(text(impl_->store->get(prefix + std::to_string(r))));
    } catch (const std::exception& e) {
      IMAPSIM_FAIL(impl_->where, ": rank ", r, " sent no ", key, " within ", impl_->config.timeout_s, " s (did it fail?): ",
                   e.what());
    }
  }
  return out;
}

}  // namespace imapsim::learning
