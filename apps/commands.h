#pragma once
// Each `imapsim` subcommand lives in its own apps/cmd_<name>.cc and registers itself here.
// A handler returns the process exit code; imapsim::Error escaping it is printed as
// "imapsim <command>: <message>" with exit code 1 by main.cc.
#include <CLI/CLI.hpp>
#include <functional>

namespace imapsim::apps {

using Handler = std::function<int()>;

// Adds the subcommand's options to `sub` and returns the function that runs it.
Handler register_validate(CLI::App& sub);
Handler register_run(CLI::App& sub);
Handler register_render(CLI::App& sub);
Handler register_train(CLI::App& sub);
Handler register_eval(CLI::App& sub);
// `eval planning` (cmd_eval_planning.cc, built with the planners): returns -1 unless it ran.
Handler add_eval_planning(CLI::App& eval);
// `eval closed-loop` (cmd_eval_closed_loop.cc): returns -1 unless it ran.
Handler add_eval_closed_loop(CLI::App& eval);
// `eval sim-agents` and `eval merge` (cmd_eval_sim_agents.cc): return -1 unless they ran.
Handler add_eval_sim_agents(CLI::App& eval);
Handler add_eval_merge(CLI::App& eval);
Handler register_bench(CLI::App& sub);

}  // namespace imapsim::apps
