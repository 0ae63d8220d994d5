// The `imapsim` command line: one subcommand per apps/cmd_*.cc file.
#include <malloc.h>

#include <iostream>
#include <map>
#include <string>

#include "agents/imap/imap_registration.h"
#include "apps/commands.h"
#include "planners/planner_registration.h"
#include "env/core/error.h"

int main(int argc, char** argv) {
  using namespace imapsim::apps;
  // LibTorch allocates and frees megabytes of tensors per policy step. With glibc's defaults
  // the freed memory goes back to the kernel and is faulted in again on the next step: training
  // spent 35% of its time in the kernel (20 M page faults per epoch). Keep it in the heap.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  imapsim::imap::register_imap_controller();  // the `imap` controller for scenario YAMLs
  imapsim::planners::register_planner_controllers();  // ilf_mpc, ibr_mpc, mpc for the ego
  CLI::App app{"imapsim: multi-agent driving simulator for interactive prediction and planning"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "imapsim 0.1.0");

  struct Entry {
    const char* name;
    const char* help;
    Handler (*registrar)(CLI::App&);
  };
  const Entry entries[] = {
      {"run", "Run one episode of a scenario YAML or WOMD file and print its metrics", register_run},
      {"validate", "Load data files and print a one-line summary of each", register_validate},
      {"render", "Draw a data file's scene at one step to a PNG (headless OSMesa)", register_render},
      {"train", "Train an IMAP policy by model-based imitation learning (BPTT through the unicycle)", register_train},
      {"eval", "Evaluate predictors on recorded scenes (the paper's ablation table)", register_eval},
      {"bench", "Benchmarks that run episodes (reactivity probe)", register_bench},
  };
  std::map<std::string, Handler> handlers;
  for (const auto& e : entries) handlers[e.name] = e.registrar(*app.add_subcommand(e.name, e.help));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const std::string name = app.get_subcommands().front()->get_name();
  try {
    return handlers.at(name)();
  } catch (const imapsim::Error& e) {
    std::cerr << "imapsim " << name << ": " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "imapsim " << name << ": internal error: " << e.what() << "\n";
    return 2;
  }
}
