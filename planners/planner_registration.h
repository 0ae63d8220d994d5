#pragma once
// Registering the planner controllers without seeing LibTorch or the planners' internals: what
// the command line and the Python module include (planners/planner_controller.h is the rest).

namespace imapsim::planners {

// Adds ilf_mpc, ibr_mpc and mpc to the controller registry. Idempotent, thread-safe.
void register_planner_controllers();

}  // namespace imapsim::planners
