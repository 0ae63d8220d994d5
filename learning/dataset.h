#pragma once
// Training/evaluation windows cut from recorded scenes. A window is (scene, start step t0):
// history steps t0 - history_steps .. t0 and future steps t0 + 1 .. t0 + horizon, re-centred on
// a centre agent (the ego, or a random agent under augmentation) at t0, with up to max_agents
// agents (the centre first, then the nearest others valid at t0 within agent_radius_m) and up to
// max_polylines map segments of points_per_segment points nearest to the centre.
//
// Tensor layouts (see SceneTensors in scene_tensors.h; T = history_steps + 1 + horizon):
//   states [B, A, T, 5] = [x_m, y_m, cos, sin, speed_mps], speed = |logged velocity|
//   valid  [B, A, T]; attr [B, A, 6] = [length_m, width_m, type one-hot]
//   map_points [B, L, P, 15] = [x_m, y_m, ux, uy, light one-hot (stop, caution, go, unknown),
//   road type one-hot]; (ux, uy) is the unit direction to the next point of the polyline.
// Invalid samples are zero in every tensor (never the data's -10000 fillers). The per-window
// featurisation lives in featurize.h, shared with the closed-loop controller.
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "learning/featurize.h"
#include "learning/scene_tensors.h"
#include "env/scenario.h"

namespace imapsim::learning {

struct WindowConfig {
  int history_steps = 10;   // 1 s before t0 (11 steps with t0)
  int horizon = 30;         // 3 s
  int max_agents = 16;
  double agent_radius_m = 50.0;
  int max_polylines = 96;
  int points_per_segment = 20;
  double map_radius_m = 80.0;
  MapSelection map_selection = MapSelection::kCentre;  // the local models use kAgents
  int steps() const { return history_steps + 1 + horizon; }
};

struct AugmentConfig {
  double recentre_probability = 0.0;  // re-centre on a random agent valid at t0 (paper: 0.1)
  double transform_probability = 0.0; // random SE(2) perturbation of the frame (paper: 0.1)
  double max_shift_m = 10.0;          // dx, dy ~ U[-max, max]
  double max_yaw_rad = 0.8;           // dphi ~ U[-max, max]
  double nlls_probability = 0.0;      // NLLS-perturb one agent of the window (map_nlls)
  // Reaction training (DESIGN section 4, issue 11): in a window drawn with force_probability,
  // each agent valid over the whole future is teacher-forced along its log with
  // force_agent_probability (the centre agent with force_ego_probability), as planning forces
  // the ego along a plan; SceneTensors::forced marks them and the loss skips them. With
  // brake_probability one forced agent faster than 3 m/s instead brakes along its logged path
  // at U[2, 5] m/s^2 (a braking-leader curriculum the data lacks); the other agents' future
  // samples within brake_clear_m of its new position are then no longer targets (valid = 0):
  // what they did in the log was a reaction to a leader that no longer drives that way.
  // With brake_followers the vehicles behind it in its lane (and behind those, in a chain) are
  // not cleared but given a counterfactual target: their logged path driven at the lower of the
  // logged speed and an IDM speed behind the braked car ahead (follower_* below: the IDM
  // controller's defaults but a 1 s time headway instead of 1.5 s, so that a follower at a
  // short human headway is not braked harder than its leader's braking asks), so the loss asks
  // a follower to brake, which the log never shows. A forced follower is driven
  // the same way, so no forced input drives through the stopped leader. The braking leader is
  // then drawn among the candidates that have such a follower, when any has.
  double force_probability = 0.0;
  double force_agent_probability = 0.3;
  double force_ego_probability = 0.5;
  double brake_probability = 0.0;
  // The braking leader is drawn from its pool with weight speed^k at t0 (0: uniformly). Fast pairs
  // are rare in the data (0.4% of start steps hold a follower above 25 m/s), and they are the
  // ones that still rear-end in `bench reactivity`.
  double brake_speed_exponent = 0.0;
  double brake_clear_m = 10.0;
  bool brake_followers = false;
  // A braking leader at least synthetic_follower_min_speed_mps fast with no follower of its own
  // gets, with this probability, a synthetic one: a copy of its logged motion one car length plus
  // U[synthetic_headway_min_s, _max_s] x its speed behind it along its path, then driven behind
  // it as brake_followers drives a real follower (the free agent slot, else the farthest agent's).
  // Train holds a follower above 25 m/s in 0.5% of its windows, val in 5%: this makes fast
  // following with a braking leader as common as fast leaders are (2.6% of train windows).
  double synthetic_follower_probability = 0.0;
  double synthetic_follower_min_speed_mps = 15.0;
  double synthetic_headway_min_s = 0.3;
  double synthetic_headway_max_s = 1.2;
  double follower_time_headway_s = 1.0;   // IDM's T
  double follower_min_gap_m = 2.0;        // IDM's s0
  double follower_accel_mps2 = 1.5;       // IDM's a
  double follower_decel_mps2 = 2.0;       // IDM's comfortable b
  double follower_max_decel_mps2 = 5.0;   // the dynamics' bound
  // How a counterfactual follower's target reacts. false: its logged path at the lower of the
  // logged speed and the IDM speed behind the braked car ahead. At a human headway shorter than
  // IDM's 1 s (most fast following: 0.7-0.9 s) that target brakes from the first step, before
  // the leader has slowed, from a history that in the log leads to no braking at all. true
  // (reaction only): the logged speed minus the integral of how much harder IDM brakes behind
  // the braked leader than behind the logged one, both from the follower's driven state. The
  // target is the log until the braked leader differs from its log, then brakes as hard as the
  // closing speed asks (the difference is not capped; the speed falls by at most
  // follower_max_decel_mps2).
  bool follower_reacts_to_change = false;
  static AugmentConfig paper(bool nlls) { return {0.1, 0.1, 10.0, 0.8, nlls ? 0.1 : 0.0}; }
};

struct WindowRef {
  int scene = 0;
  int t0 = 0;
};

class WindowDataset {
 public:
  // Keeps the scenes whose log reaches t0 + horizon for some t0 in [t0_min, t0_max] (11-step
  // test-split files have no future and are skipped), and lists the windows t0_min, t0_min +
  // t0_stride, ... where the scene's ego is valid at t0. Scenes without an ego get one by
  // choose_ego. Preprocesses the map into segments once.
  WindowDataset(std::vector<Scenario> scenes, const WindowConfig& config, int t0_min, int t0_max,
                int t0_stride = 1);

  const WindowConfig& config() const { return config_; }
  std::size_t size() const { return windows_.size(); }
  std::size_t num_scenes() const { return scenes_.size(); }
  const WindowRef& window(std::size_t i) const { return windows_.at(i); }
  const Scenario& scene(int i) const { return scenes_.at(static_cast<std::size_t>(i)).scenario; }
  // Track indices of window i's agents without augmentation, in tensor order (the scene's ego
  // first, then the nearest others), as batch() lays them out.
  std::vector<int> window_agents(std::size_t i) const;
  // The largest speed at t0 among window i's vehicles (0 without one).
  double fastest_vehicle_mps(std::size_t i) const;

  // Builds the tensors of the given windows. With `rng`, applies `augment`; without, the
  // window is centred on the scene's ego with no perturbation. Deterministic for a given rng
  // state.
  SceneTensors batch(std::span<const std::size_t> indices, std::mt19937_64* rng = nullptr,
                     const AugmentConfig& augment = {}) const;

 private:
  struct SceneData {
    Scenario scenario;
    std::vector<MapSegment> segments;  // split_map of the road graph, once per scene
  };
  void fill_window(const SceneData& s, int t0, std::mt19937_64* rng, const AugmentConfig& aug,
                   float* states, float* valid, float* attr, float* points, float* pmask,
                   float* forced, float* reacting) const;
  // Draws the teacher-forced agents of one window (and the braking curriculum), writing forced[]
  // and, for a braking leader, its new future states, the others' cleared targets and, with
  // brake_followers, its followers' braked targets (marked in reacting[]).
  void force_agents(std::span<const int> agents, std::mt19937_64* rng, const AugmentConfig& aug,
                    float* attr, float* states, float* valid, float* forced, float* reacting) const;

  WindowConfig config_;
  std::vector<SceneData> scenes_;
  std::vector<WindowRef> windows_;
};

}  // namespace imapsim::learning
