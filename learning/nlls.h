#pragma once
// NLLS perturbation (ChauffeurNet-style, DESIGN.md section 4): given a perturbed start state and
// the logged future, fit a dynamically feasible trajectory that rejoins the log, by nonlinear
// least squares over the actions of the differentiable unicycle.
#include <span>
#include <vector>

#include "env/dynamics.h"

namespace imapsim::learning {

struct NllsConfig {
  int iterations = 25;            // L-BFGS iterations
  double heading_weight = 4.0;    // per rad^2, relative to 1 per m^2 of position error
  double action_weight = 1e-3;    // ridge on the (pre-squash) action parameters
};

// Returns target.size() states s_1..s_N of a unicycle started at `start` with actions inside the
// bounds of `dynamics`, fitted to `target` (weights grow along the horizon so the fit may
// deviate early and must rejoin late). Deterministic.
std::vector<AgentState> nlls_rejoin(const AgentState& start, std::span<const AgentState> target,
                                    const DynamicsConfig& dynamics, const NllsConfig& config = {});

}  // namespace imapsim::learning
