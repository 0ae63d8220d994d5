#pragma once
// The command-line options that make a command one rank of several processes (train, eval
// sim-agents), with torchrun's environment variables as the fallback (learning/distributed.h).
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "learning/distributed.h"

namespace imapsim::apps {

struct DistributedOptions {
  std::optional<int> world_size, rank;
  std::optional<std::string> master;
  std::optional<double> timeout_s;
  learning::DistributedConfig config() const { return learning::distributed_config(world_size, rank, master, timeout_s); }
};

inline void add_distributed_options(CLI::App* cmd, DistributedOptions& o) {
  cmd->add_option("--world-size", o.world_size, "Processes working together (default: $WORLD_SIZE, else 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--rank", o.rank, "This process's rank, 0 .. world size - 1 (default: $RANK, else 0); rank 0 writes")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--master", o.master,
                  "HOST:PORT where rank 0 listens (default: $MASTER_ADDR:$MASTER_PORT, else 127.0.0.1:29500)");
  cmd->add_option("--dist-timeout", o.timeout_s, "Seconds to wait for a rank to join or answer (default 300)")
      ->check(CLI::PositiveNumber);
}

}  // namespace imapsim::apps
