#pragma once
// The tensors a batch of scenes is handed to a learned model in (built by WindowDataset for
// training and evaluation, by the controllers and planners in closed loop), and the feature
// widths they share. Every model family reads the same layout, so the featurisation lives once
// (featurize.h) and no model's header is needed to build or score a batch.
#include <torch/torch.h>

#include "env/road_graph.h"
#include "env/scenario.h"

namespace imapsim::learning {

// Per-agent attributes: [length_m, width_m, type one-hot (kNumAgentTypes)].
inline constexpr int kAgentAttrDim = 2 + kNumAgentTypes;
// Traffic-light classes of a map point: stop, caution, go, unknown (all zero: no light).
inline constexpr int kNumLightClasses = 4;
// Map point features: [x_m, y_m, ux, uy, light one-hot (4), road type one-hot (7)].
inline constexpr int kMapPointDim = 4 + kNumLightClasses + kNumRoadTypes;
static_assert(kMapPointDim == 15);

// A batch of scenes in their policy frames (built by WindowDataset, or by a controller).
struct SceneTensors {
  torch::Tensor states;      // [B, A, T, 5] logged states; T >= history_steps + 1
  torch::Tensor valid;       // [B, A, T] float 0/1
  torch::Tensor attr;        // [B, A, kAgentAttrDim]
  torch::Tensor map_points;  // [B, L, P, kMapPointDim]
  torch::Tensor map_mask;    // [B, L, P] float 0/1
  // Training only (AugmentConfig::force_probability): [B, A] 1 where the agent is teacher-forced
  // along states[:, :, current + 1 ..] during the rollout; undefined when nobody is.
  torch::Tensor forced;
  // Training only, defined with `forced`: [B, A] 1 where the agent's target is a counterfactual
  // follower's (AugmentConfig::brake_followers: its logged path driven IDM-braked behind a braking
  // leader, synthetic followers included), the targets that teach a reaction
  // (TrainLoopConfig::follower_weight).
  torch::Tensor reacting;
};

}  // namespace imapsim::learning
