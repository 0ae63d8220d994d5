#pragma once
// The ego reward of the planners (paper section 5.2), batched over M candidate plans and summed
// over the H steps of the horizon:
//   proximity    -w * sum_k sum_i 1 / max(||p_e,k - p_i,k||, min_distance)    (others, masked)
//   heading      -w * |wrap(phi_e,H - phi*)|                                   (terminal)
//   action       -sum_k (w_accel alpha_k^2 + w_yaw r_k^2)                      (paper: -||a||^2)
//   lane         -w * sum_k dist(p_e,k, reference polyline)                    (orthogonal distance)
//   collision    -w * sum_k sum_i overlap(ego, i)                              (circle-cover depth)
//   offroad      -w * sum_k max_c relu(r - dist(circle c, road edges))         (ego only)
//   speed        -w * sum_k (v_e,k - v*)^2                                     (not in the paper)
//   adversarial  -w * sum_k v_target,k                                         (paper's -v^a term)
// Every term is returned separately (already weighted and signed) so that a planner's
// diagnostics can show which term drives the plan; total is their sum.
//
// Collisions use a circle cover of the boxes on tensors, not FCL (env/collision): a CEM
// iteration scores M x H x (A - 1) box pairs (128 x 50 x 7 = 44,800 at paper settings) and FCL
// would need them one by one on the CPU in double precision, copied out of the tensors, and it
// answers "collides / distance" per pair; the cover is a few broadcast tensor ops over the whole
// batch and gives a graded penetration proxy (deeper overlap -> lower reward), which ranks
// candidates where a 0/1 collision flag would tie them.
// Road edges are boundaries with no inside (as in env/collision): the offroad term penalises
// the steps where the ego's cover reaches across an edge, not a plan that is wholly beyond one. Its error is conservative (the cover
// overhangs a 4.5 x 2 m box by at most 0.2 m at the long sides); metrics keep FCL.
#include <optional>

#include <torch/torch.h>

#include "planners/edge_field.h"

namespace imapsim::planners {

struct RewardWeights {
  double proximity = 1.0;
  double min_distance_m = 1.0;  // clamp of the proximity distance (keeps 1/d finite)
  double heading = 1.0;
  double accel = 1.0;           // paper: -||a||^2, i.e. 1 for both channels
  double yaw_rate = 1.0;
  double lane = 1.0;
  double collision = 100.0;
  double offroad = 10.0;
  double speed = 0.0;
  double target_speed_mps = 0.0;
  double adversarial_speed = 0.0;
};

// What the reward needs to know about the scene besides the trajectories (planning frame).
struct RewardContext {
  // Reference polyline [P, 2] (a lane centre line); undefined: no lane term.
  torch::Tensor reference;
  // Desired terminal heading; nullopt: no heading term.
  std::optional<double> target_heading_rad;
  // Agent (index on the A axis) whose speed the adversarial term lowers; -1: none.
  int adversarial_target = -1;
  // Road edges for the offroad term, either as a distance field (edge_field.h: one lookup per
  // point, the choice for real maps) or as segments [S, 4] (exact; the cost is M x H x 3 x S
  // pairs, fine for a few segments). The field wins when both are given; neither: no term.
  EdgeField road_edge_field;
  torch::Tensor road_edges;
};

// Joint trajectories of one CEM iteration. The others' tensors may have a leading size of 1
// (one prediction shared by every candidate, as the non-reactive predictors and IBR give).
struct JointTrajectories {
  torch::Tensor ego_states;   // [M, H, 5] at steps 1..H
  torch::Tensor ego_actions;  // [M, H, 2] applied at steps 0..H-1
  torch::Tensor ego_size;     // [2] length, width
  torch::Tensor agent_states; // [M or 1, A, H, 5]
  torch::Tensor agent_mask;   // [M or 1, A, H] float; 0 for the ego's own row and absent agents
  torch::Tensor agent_sizes;  // [A, 2]
};

struct RewardTerms {
  torch::Tensor proximity, heading, action, lane, collision, offroad, speed, adversarial;  // [M]
  torch::Tensor total;                                                                    // [M]
};

RewardTerms evaluate_reward(const RewardWeights& weights, const RewardContext& context,
                            const JointTrajectories& trajectories);

}  // namespace imapsim::planners
