#pragma once
// Several processes (on one machine or several) working as one: data-parallel training and
// evaluations split over scenes. Built on torch.distributed's c10d, the layer PyTorch's DDP uses:
// a TCPStore at the master for the rendezvous and small messages, and a Gloo process group for
// the gradient all-reduce. Nothing here is home-made networking.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace imapsim::learning {

struct DistributedConfig {
  int world_size = 1;
  int rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  double timeout_s = 300.0;  // joining, each collective, each message
  bool enabled() const { return world_size > 1; }
};

// The command-line options where given, else torchrun's environment variables WORLD_SIZE, RANK,
// MASTER_ADDR and MASTER_PORT, else one process. `master` is HOST:PORT. Throws Error on values
// that cannot be right (a rank outside [0, world size), a port outside 1..65535, a bad number).
DistributedConfig distributed_config(std::optional<int> world_size, std::optional<int> rank,
                                     std::optional<std::string> master, std::optional<double> timeout_s);

class ProcessGroup {
 public:
  // Joins the group: rank 0 listens at the master's port, the others connect to it; every rank
  // then checks that all were started with the same world size and `fingerprint` (a description
  // of the run that must agree, e.g. the training settings). Throws Error, naming the address
  // and the ranks concerned, when the port is in use, the master cannot be reached, a rank does
  // not join within the timeout, or the settings differ.
  ProcessGroup(const DistributedConfig& config, const std::string& fingerprint);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  int rank() const;
  int world_size() const;

  // In place: the element-wise sum of `tensor` over the ranks (a contiguous float tensor, the
  // same shape everywhere). Throws Error naming `what` when a rank is lost or times out.
  void allreduce_sum(torch::Tensor& tensor, const std::string& what);
  // Every rank's `mine` in rank order, at rank 0; an empty vector elsewhere. `key` names the
  // exchange (use a new one for each).
  std::vector<std::string> gather_at_root(const std::string& key, const std::string& mine);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imapsim::learning
