#pragma once
// Batched point-to-segment distances on tensors: the planners' rewards (road edges, the reference
// line) and the training's road-edge penalty measure distances to map segments with these.
// Everything broadcasts over leading dimensions, so the M candidates x H steps of a CEM
// iteration, or the B windows x A agents x T steps of a training batch, take a few tensor ops.
#include <torch/torch.h>

namespace imapsim::learning {

// Squared distances from points [..., 2] to segments [..., S, 4] = (x0, y0, x1, y1) -> [..., S].
// The segments' leading dimensions broadcast against the points' (segments [S, 4] for one
// shared set; [B, 1, S, 4] for points [B, N, 2] with a set per batch row). A zero-length segment
// is its start point.
torch::Tensor point_segment_sq_distances(const torch::Tensor& points, const torch::Tensor& segments);
// The same, not squared.
torch::Tensor point_segment_distances(const torch::Tensor& points, const torch::Tensor& segments);
// The minimum over the segments: [..., 2] x [S, 4] -> [...] (S >= 1).
torch::Tensor point_segments_min_distance(const torch::Tensor& points, const torch::Tensor& segments);

// Consecutive points of a polyline [P, 2] as segments [max(P - 1, 1), 4].
torch::Tensor polyline_segments(const torch::Tensor& polyline);
// Distances from points [..., 2] to a polyline [P, 2] (P >= 1) -> [...]: the minimum over its
// segments (a single point when P == 1).
torch::Tensor point_polyline_distance(const torch::Tensor& points, const torch::Tensor& polyline);

}  // namespace imapsim::learning
