#pragma once
// Synthetic planning scenes for the planner tests: the straight two-lane road of
// tests/support/scene_builder.h (lanes at y = 0 and 3.7 m, road edges at -1.85 and 5.55 m), the
// ego at the origin at 10 m/s in the right lane at the current step (10), and a few others.
// Built through WindowDataset, as a controller will build them, so the frame is the policy's
// (ego-centred; here the identity because the ego sits at the origin facing +x).
#include <vector>

#include "learning/dataset.h"
#include "agents/imap/imap_model.h"
#include "learning/predictor.h"
#include "tests/support/scene_builder.h"

namespace imapsim::planners::testing {

// Agent rows: 0 ego (0, 0) 10 m/s; 1 left lane 10 m behind at 10 m/s; 2 right lane 25 m ahead
// at 3 m/s (a slow car the ego closes on at 7 m/s); 3 left lane 45 m ahead at 10 m/s.
inline Scenario lane_change_scene() {
  using imapsim::testing::straight_track;
  std::vector<Track> t;
  t.push_back(straight_track(1, 0.0, 0.0, 10.0));
  t.push_back(straight_track(2, -10.0, 3.7, 10.0));
  t.push_back(straight_track(3, 25.0, 0.0, 3.0));
  t.push_back(straight_track(4, 45.0, 3.7, 10.0));
  return imapsim::testing::scenario_with(std::move(t));
}

// max_agents above the scene's 4 pads the A axis with absent agents (valid 0), as windows of
// real scenes with few agents are padded.
inline learning::PredictionScene planning_scene(const Scenario& s, int log_horizon = 50, int max_agents = 4) {
  learning::WindowConfig wc;
  wc.history_steps = 10;
  wc.horizon = log_horizon;
  wc.max_agents = max_agents;
  wc.max_polylines = 16;
  learning::WindowDataset data({s}, wc, 10, 10);
  const std::vector<std::size_t> first{0};
  learning::PredictionScene ps;
  ps.scene = data.batch(first);
  ps.current = 10;
  ps.history_steps = 10;
  ps.ego_index = 0;
  return ps;
}

// A random (untrained) IMAP network with a fixed seed: it reacts to the ego through the
// InterGNN edges and the intent attention, which is all the interface tests need.
inline imap::ImapNet random_net(imap::Variant variant = imap::Variant::kMap) {
  torch::manual_seed(11);
  imap::ImapConfig c;
  c.variant = variant;
  imap::ImapNet net(c);
  net->eval();
  return net;
}

}  // namespace imapsim::planners::testing
