#pragma once
// Distance to the nearest road edge, sampled once per plan on a grid around the ego, so that the
// offroad term costs one bilinear lookup per point. The exact alternative (every ego circle
// against every edge segment) is M x H x 3 x S pairs: with WOMD's 0.5 m edge sampling, S is
// about 1,000 within 60 m, and at paper settings (128 x 50) that was ~1.5 s of CPU per CEM
// iteration on the development machine, against milliseconds for the lookup.
//
// Accuracy: the field is exact at cell centres and bilinear in between, so it overestimates the
// distance by at most about cell / sqrt(2) near an edge (0.14 m at 0.2 m cells) and is exact to
// rounding elsewhere. Points outside the grid, or farther than cap_m from every edge, read
// cap_m ("no edge nearby").
#include <torch/torch.h>

namespace imapsim::planners {

struct EdgeFieldConfig {
  double half_extent_m = 80.0;  // the grid covers centre +- half_extent in x and y
  double cell_m = 0.2;
  double cap_m = 3.0;           // distances are clamped here (>= the largest cover radius)
};

class EdgeField {
 public:
  EdgeField() = default;
  // segments [S, 4] (x0, y0, x1, y1) in the planning frame; centre (x, y) in that frame.
  EdgeField(const torch::Tensor& segments, double centre_x_m, double centre_y_m, const EdgeFieldConfig& config = {});

  bool empty() const { return !field_.defined(); }
  const EdgeFieldConfig& config() const { return config_; }
  // points [..., 2] -> distances [...] (dtype of points), capped at cap_m.
  torch::Tensor distance(const torch::Tensor& points) const;

 private:
  EdgeFieldConfig config_;
  double x0_m_ = 0.0, y0_m_ = 0.0;  // centre of cell (0, 0)
  long n_ = 0;                      // cells per side
  torch::Tensor field_;             // [1, 1, n, n] float: cap_m - distance (>= 0), so that the
                                    // zero padding of grid_sample outside the grid reads cap_m
};

}  // namespace imapsim::planners
