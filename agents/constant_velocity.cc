#include "agents/constant_velocity.h"

#include "agents/registry.h"
#include "env/core/error.h"

namespace imapsim {

ConstantVelocityController::ConstantVelocityController(const ControllerParams& params)
    : yaw_rate_from_history_(params.get_bool("yaw_rate_from_history", false)) {}

void ConstantVelocityController::reset(const WorldView& world, std::span<const int> agents,
                                       std::uint64_t) {
  const Scenario& sc = world.scenario;
  yaw_rate_radps_.assign(sc.tracks.size(), 0.0);
  if (!yaw_rate_from_history_) return;
  const int t = world.now().step;
  for (int i : agents) {
    IMAPSIM_CHECK(i >= 0 && i < static_cast<int>(sc.tracks.size()), "agent index ", i);
    const Track& track = sc.tracks[static_cast<std::size_t>(i)];
    // Headings are recorded unwrapped; the difference is wrapped so a crossing of +-pi does
    // not read as a full turn.
    if (track.valid_at(t) && track.valid_at(t - 1) && sc.dt_s > 0)
      yaw_rate_radps_[static_cast<std::size_t>(i)] =
          wrap_angle(track.heading_rad[static_cast<std::size_t>(t)] -
                     track.heading_rad[static_cast<std::size_t>(t - 1)]) /
          sc.dt_s;
  }
}

void ConstantVelocityController::act(const WorldView&, std::span<const int> agents,
                                     std::span<Action> out) {
  IMAPSIM_CHECK(out.size() == agents.size(), "act: ", out.size(), " actions for ", agents.size(),
                " agents");
  for (std::size_t k = 0; k < agents.size(); ++k) {
    const auto i = static_cast<std::size_t>(agents[k]);
    out[k] = Action{0.0, i < yaw_rate_radps_.size() ? yaw_rate_radps_[i] : 0.0};
  }
}

}  // namespace imapsim
