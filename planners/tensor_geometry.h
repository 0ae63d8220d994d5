#pragma once
// Batched 2-D geometry on tensors for the planners' rewards: a circle cover of agent boxes and
// wrapped angle differences (point-to-segment distances: learning/segment_distances.h). Everything broadcasts over leading
// dimensions, so the M candidates x H steps of a CEM iteration are scored in a few tensor ops.
#include <torch/torch.h>

namespace imapsim::planners {

// Circle cover of oriented boxes: kCoverCircles circles of equal radius, centred on the box's
// long axis at -L/2 + L/(2n) (2j + 1), radius sqrt((L / 2n)^2 + (W / 2)^2), so that the union
// contains the box. Cheap and conservative (it overhangs the box's long sides by at most
// r - W/2: 0.2 m for a 4.5 x 2 m car).
inline constexpr int kCoverCircles = 3;
// states [..., 5] (x, y, cos, sin, v), sizes [..., 2] (length, width), broadcastable against
// states' leading dimensions -> centres [..., kCoverCircles, 2].
torch::Tensor cover_centres(const torch::Tensor& states, const torch::Tensor& sizes);
// sizes [..., 2] -> radii [...].
torch::Tensor cover_radius(const torch::Tensor& sizes);

// Penetration proxy of two circle-covered boxes: max over circle pairs of
// relu(r_a + r_b - |c_a - c_b|); 0 when the covers do not touch. centres [..., n, 2], radii
// [...] broadcastable -> [...].
torch::Tensor cover_overlap(const torch::Tensor& centres_a, const torch::Tensor& radius_a,
                            const torch::Tensor& centres_b, const torch::Tensor& radius_b);

// Heading angle of states [..., 5] in (-pi, pi].
torch::Tensor heading_of(const torch::Tensor& states);
// Wraps angles to [-pi, pi] (atan2 of sin and cos; exact enough for rewards).
torch::Tensor wrap_angle(const torch::Tensor& angles);

}  // namespace imapsim::planners
