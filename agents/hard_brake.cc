#include "agents/hard_brake.h"

#include <algorithm>

#include "agents/registry.h"
#include "env/core/error.h"
#include "env/core/geometry.h"

namespace imapsim {

HardBrakeController::HardBrakeController(const ControllerParams& p)
    : decel_(p.get("decel_mps2", 4.0)), accel_(p.get("accel_mps2", 0.0)) {
  if (!(decel_ > 0)) IMAPSIM_FAIL("hard_brake: decel_mps2 must be > 0, got ", decel_);
  if (p.has("accel_mps2") && !(accel_ > 0)) IMAPSIM_FAIL("hard_brake: accel_mps2 must be > 0, got ", accel_);
  if (p.has("accel_mps2") && p.has("decel_mps2"))
    IMAPSIM_FAIL("hard_brake: give decel_mps2 or accel_mps2, not both");
}

void HardBrakeController::reset(const WorldView& world, std::span<const int> agents, std::uint64_t) {
  paths_.clear();
  const Scenario& sc = world.scenario;
  const int start = world.now().step;
  for (int i : agents) {
    IMAPSIM_CHECK(i >= 0 && i < static_cast<int>(sc.tracks.size()), "hard_brake: agent index ", i, " of ",
                  sc.tracks.size(), " tracks");
    const Track& t = sc.tracks[static_cast<std::size_t>(i)];
    Path p;
    for (int k = std::max(start, 0); k < sc.num_steps && t.valid_at(k); ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const double s = p.s.empty() ? 0.0 : p.s.back() + (t.position_m[uk] - t.position_m[uk - 1]).norm();
      p.s.push_back(s), p.heading.push_back(t.heading_rad[uk]);
    }
    paths_[i] = std::move(p);
  }
}

void HardBrakeController::act(const WorldView& world, std::span<const int> agents, std::span<Action> out) {
  IMAPSIM_CHECK(out.size() == agents.size(), "act: ", out.size(), " actions for ", agents.size(), " agents");
  const double dt = world.dynamics.dt_s;
  for (std::size_t k = 0; k < agents.size(); ++k) {
    const auto path = paths_.find(agents[k]);
    IMAPSIM_CHECK(path != paths_.end(), "hard_brake: agent ", agents[k], " was not given at reset");
    Path& p = path->second;
    const double v = std::max(0.0, world.now().agents[static_cast<std::size_t>(agents[k])].speed_mps);
    double kappa = 0.0;
    const auto it = std::upper_bound(p.s.begin(), p.s.end(), p.travelled_m);
    const std::size_t j = it == p.s.begin() ? 0 : static_cast<std::size_t>(it - p.s.begin()) - 1;
    if (j + 1 < p.s.size() && p.s[j + 1] - p.s[j] > 0.2)
      kappa = wrap_angle(p.heading[j + 1] - p.heading[j]) / (p.s[j + 1] - p.s[j]);
    const double accel = accel_ > 0 ? accel_ : dt > 0 ? -std::min(decel_, v / dt) : -decel_;
    out[k] = Action{accel, v * kappa};
    p.travelled_m += v * dt;
  }
}

std::unique_ptr<Controller> make_hard_brake_controller(const ControllerParams& params) {
  return std::make_unique<HardBrakeController>(params);
}

}  // namespace imapsim
