// IDM on real WOMD scenes: every vehicle valid at the current step is driven by IDM for 50
// steps (5 s) while the other agents replay their logs, as the Env would run it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "agents/idm.h"
#include "env/io/scenario_loader.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

bool finite(const AgentState& s) {
  return std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.cos_heading) &&
         std::isfinite(s.sin_heading) && std::isfinite(s.speed_mps);
}

AgentState logged_state(const Track& t, int step) {
  const auto k = static_cast<std::size_t>(step);
  return AgentState::from_pose(t.position_m[k], t.heading_rad[k], t.velocity_mps[k].norm());
}

// The first scenes of val/ (sorted) with at least 61 steps.
std::vector<std::filesystem::path> scenes(std::size_t count) {
  std::vector<std::filesystem::path> all;
  for (const auto& e : std::filesystem::directory_iterator(testing::shared_data_dir() / "womd" / "val"))
    all.push_back(e.path());
  std::sort(all.begin(), all.end());
  std::vector<std::filesystem::path> picked;
  for (const auto& p : all) {
    if (picked.size() == count) break;
    if (load_scenario(p).num_steps >= 61) picked.push_back(p);
  }
  return picked;
}

TEST(IdmWomd, VehiclesStayFiniteAndOnTheirLanes) {
  const auto paths = scenes(6);
  ASSERT_EQ(paths.size(), 6u);
  int lane_followers = 0, checked_steps = 0;
  for (const auto& path : paths) {
    SCOPED_TRACE(path.filename().string());
    Scenario sc = load_scenario(path);
    const int start = sc.current_step;
    transform_scenario(sc, ego_frame(sc, start));
    const int n = static_cast<int>(sc.tracks.size());

    std::vector<int> idm_agents;
    std::vector<std::uint8_t> is_idm(static_cast<std::size_t>(n), 0);
    EnvState s0;
    s0.step = start;
    s0.agents.resize(static_cast<std::size_t>(n));
    s0.present.assign(static_cast<std::size_t>(n), 0);
    for (int i = 0; i < n; ++i) {
      const Track& t = sc.tracks[static_cast<std::size_t>(i)];
      if (!t.valid_at(start)) continue;
      s0.present[static_cast<std::size_t>(i)] = 1;
      s0.agents[static_cast<std::size_t>(i)] = logged_state(t, start);
      if (t.type == AgentType::kVehicle) {
        idm_agents.push_back(i);
        is_idm[static_cast<std::size_t>(i)] = 1;
      }
    }
    ASSERT_GT(idm_agents.size(), 0u);

    DynamicsConfig dyn;
    std::vector<EnvState> history{s0};
    IdmController idm;
    idm.reset(WorldView{sc, dyn, history, start}, idm_agents, 0);
    for (int i : idm_agents) lane_followers += idm.lane_of(i).has_value();

    std::vector<Action> out(idm_agents.size());
    for (int step = 0; step < 50; ++step) {
      idm.act(WorldView{sc, dyn, history, start}, idm_agents, out);
      EnvState next = history.back();
      next.step += 1;
      for (std::size_t k = 0; k < idm_agents.size(); ++k) {
        ASSERT_TRUE(std::isfinite(out[k].accel_mps2) && std::isfinite(out[k].yaw_rate_radps));
        Action a = out[k];
        EXPECT_FALSE(clip_action(a, dyn));  // IDM keeps inside the bounds itself
        const auto i = static_cast<std::size_t>(idm_agents[k]);
        next.agents[i] = step_unicycle(history.back().agents[i], a, dyn);
      }
      for (int i = 0; i < n; ++i) {  // log replay for everyone else
        const auto ui = static_cast<std::size_t>(i);
        if (is_idm[ui]) continue;
        const Track& t = sc.tracks[ui];
        next.present[ui] = t.valid_at(next.step);
        if (next.present[ui]) next.agents[ui] = logged_state(t, next.step);
      }
      history.push_back(std::move(next));

      for (int i : idm_agents) {
        const AgentState& s = history.back().agents[static_cast<std::size_t>(i)];
        ASSERT_TRUE(finite(s)) << "agent " << i << " step " << step;
        if (const auto lane = idm.lane_of(i)) {
          EXPECT_LE(sc.road_graph.project(*lane, s.position()).distance_m, 3.0)
              << "agent " << i << " left lane " << *lane << " at step " << step;
          ++checked_steps;
        }
      }
    }
  }
  // Most vehicles are on a lane; the check above must have had something to check.
  EXPECT_GT(lane_followers, 20);
  EXPECT_GT(checked_steps, 1000);
}

}  // namespace
}  // namespace imapsim
