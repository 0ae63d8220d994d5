#include "planners/ego_rollout.h"

#include "learning/torch_unicycle.h"
#include "env/core/error.h"

namespace imapsim::planners {

torch::Tensor rollout_ego(const torch::Tensor& state0, const torch::Tensor& actions, const DynamicsConfig& dynamics) {
  IMAPSIM_CHECK(state0.numel() == 5, "ego state0 must hold 5 values, got ", state0.sizes());
  IMAPSIM_CHECK(actions.dim() == 3 && actions.size(2) == 2, "ego actions must be [M, H, 2], got ", actions.sizes());
  const long m = actions.size(0);
  return learning::unicycle_rollout(state0.reshape({1, 5}).to(actions.options()).expand({m, 5}), actions, dynamics);
}

}  // namespace imapsim::planners
