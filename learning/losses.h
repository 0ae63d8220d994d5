#pragma once
// Losses on rolled-out trajectories, written on the state layout of torch_unicycle.h and the
// attributes of scene_tensors.h only, so that every model family trained through
// training_loop.h (IMAP, SAMPP*) shares them and none needs another's network to use them.
#include <torch/torch.h>

namespace imapsim::learning {

// Element-wise Huber of x with threshold delta.
torch::Tensor huber(const torch::Tensor& x, double delta);
// Wrapped heading difference of states p and t ([..., 5]) from their (cos, sin) pairs.
torch::Tensor heading_error(const torch::Tensor& p, const torch::Tensor& t);

// Masked imitation loss: mean over valid (agent, step) of Huber(dx) + Huber(dy) +
// heading_weight * Huber(wrapped heading error). pred/target [B, A, H, 5], valid [B, A, H].
torch::Tensor imitation_loss(const torch::Tensor& pred, const torch::Tensor& target,
                             const torch::Tensor& valid, double huber_delta, double heading_weight);

// Imitation loss with a per-agent weight [B, A] (the moving-agent weighting): sum of weight *
// per-sample loss over valid samples, divided by the sum of the weights of the valid samples.
torch::Tensor weighted_imitation_loss(const torch::Tensor& pred, const torch::Tensor& target,
                                      const torch::Tensor& valid, const torch::Tensor& agent_weight,
                                      double huber_delta, double heading_weight);

// Soft overlap penalty of rolled-out vehicles (pedestrians excepted): each vehicle is three
// circles of radius 0.4 width along its length; the penalty is the squared overlap depth of
// every circle pair of two different agents, summed over pairs and steps and divided by the
// number of present agent-steps. Pairs already overlapping in the log at t0 (annotation noise,
// parked rows) and pairs of two forced agents are left out. states [B, A, H, 5], attr
// [B, A, kAgentAttrDim], present [B, A], forced [B, A] or undefined, start [B, A, 5] (t0).
torch::Tensor collision_loss(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& present,
                             const torch::Tensor& forced, const torch::Tensor& start);

// Time-headway penalty on a rollout: for every ordered pair (follower i, leader j) of present
// non-pedestrians, at every step, with j ahead of i in i's frame (longitudinal offset > 0) and
// laterally overlapping it (|lateral offset| < (w_i + w_j) / 2, fading linearly over one more
// metre), the bumper gap g = lon - (l_i + l_j) / 2 and the desired gap d = gap_m + v_i * time_s
// give the violation relu(d - g), costed by a Huber of 1 m. The leader's state is detached: keeping the distance is the follower's
// job. Pairs below the desired gap at the start and pairs of two forced agents are left out, as
// in collision_loss. Mean over present agents and steps.
torch::Tensor headway_loss(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& present,
                           const torch::Tensor& forced, const torch::Tensor& start, double time_s, double gap_m);

// Road-edge penalty on a rollout: for every present, non-forced vehicle or cyclist at every step,
// the signed distance of its centre to the line of the nearest road-edge segment of the
// window's map (consecutive road-edge points of map_points [B, L, P, kMapPointDim] with
// map_mask [B, L, P]; positive on the right of the edge's direction, off the road, as WOMD
// orients its edges) gives the violation relu(distance + width / 2 + margin_m): the box reaching
// within margin_m of the edge or across it. Costed by a Huber of 1 m; only where the nearest
// segment lies within 3 m (beyond, the line says nothing). Agents already that close at
// `start` [B, A, 5] (parked at the kerb, annotation noise) are left out. Mean over present
// agents and steps. The nearest segment is found without gradient; the distance to it has one.
torch::Tensor offroad_loss(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& present,
                           const torch::Tensor& forced, const torch::Tensor& start, const torch::Tensor& map_points,
                           const torch::Tensor& map_mask, double margin_m);

// The overlap of every pair of rolled-out agents (three circles each, as collision_loss):
// states [B, A, H, 5] -> squared overlap depth summed over the circle pairs [B, i, j, H].
torch::Tensor circle_overlap(const torch::Tensor& states, const torch::Tensor& attr);
// [B, i, j] 1 for the pairs collision_loss costs: present non-pedestrians, not the same agent,
// not both forced, not overlapping already at `start` [B, A, 5].
torch::Tensor collision_pair_mask(const torch::Tensor& attr, const torch::Tensor& present, const torch::Tensor& forced,
                                  const torch::Tensor& start);

}  // namespace imapsim::learning
