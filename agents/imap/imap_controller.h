#pragma once
// The `imap` controller: drives its agents with a trained IMAP policy in closed loop
// (DESIGN.md section 4). Registered by register_imap_controller(); YAML params are documented
// in scenarios/README.md:
//   model           path of the model file (required; relative to the scenario YAML's folder,
//                   see resolve_data_path in env/env_config.h)
//   mode            mean (default: the squashed Gaussian's mean) | sample (reparametrised
//                   samples from a torch generator seeded by the controller's reset seed, which
//                   EpisodeRunner draws from the episode seed)
//   max_agents      size of the policy scene (default: the model's training window, 16)
//   agent_radius_m  context agents within this distance of the frame centre (default: the
//                   model's window, 50 m)
//   reanchor_steps  frame re-anchoring period in steps (default 30, the training horizon;
//                   0 = keep the first frame for the whole episode)
//   standstill_accel_mps2  a vehicle below 0.2 m/s whose policy asks for less acceleration than
//                   this stays stopped (default 0.5; 0 = the raw policy); see ImapControllerConfig
//
// Policy scene. At each anchor step t_a the controller builds a window as WindowDataset does for
// training (learning/featurize.h: the same code): the frame centre is the scenario's ego when
// it is present, otherwise the first present controlled agent; the scene holds the centre, every
// present controlled agent and the nearest other present agents within agent_radius_m, up to
// max_agents in all (controlled agents are never dropped, so the scene can be larger), ordered
// by distance to the centre; the map is the max_polylines segments nearest the centre, with the
// traffic lights of step t_a. Agents driven by other controllers (the ego's planner, log
// replay, IDM, ...) are context: their states are teacher-forced, i.e. read from the world each
// step, exactly like the ego forced along a plan in rollout().
//
// Recurrence. At an anchor the GRU states start at h = 0 and the history_steps (10) steps before
// t_a are encoded with teacher forcing: logged states before the episode's start step, executed
// states (WorldView::history) after it. Every act() then feeds the current states of all agents
// of the scene through one batched ImapNet::step, keeps each agent's GRU state, and returns the
// mean (or sampled) action of the controlled agents. An agent that leaves (log end, termination)
// is masked from then on; agents appearing later join at the next anchor.
//
// Frame policy for long episodes. The policy was trained on windows centred on the ego at t0
// with 1 s of history and a 3 s rollout. Every reanchor_steps steps the controller starts a new
// window: a frame centred on the centre agent's current (executed) state, a fresh agent and map
// selection, and the last 1 s of executed states re-encoded from h = 0. So the policy always runs
// within the 3 s it was trained for, in a frame where positions stay near the origin. With
// reanchor_steps = 30 the first 30 actions equal an offline encode_history + rollout of the same
// window with the context agents forced (tests/agents/imap/imap_controller_test.cc).
//
// Determinism: same model, seed and torch thread count => bit-identical actions. Errors name the
// model file, the parameter, or the agent (track id).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "agents/controller.h"
#include "learning/featurize.h"
#include "agents/imap/imap_registration.h"
#include "agents/imap/model_io.h"

namespace imapsim {
struct ControllerParams;
}

namespace imapsim::imap {

// load_model through a process-wide cache keyed by the canonical path, modification time and
// size (so a file rewritten by a training job is read again). Thread-safe. The returned net is
// shared: use it for inference only.
std::shared_ptr<const LoadedModel> load_model_cached(const std::filesystem::path& path);

struct ImapControllerConfig {
  std::filesystem::path model;  // resolved path
  ActionMode mode = ActionMode::kMean;
  std::optional<int> max_agents;         // default: model window
  std::optional<double> agent_radius_m;  // default: model window
  int reanchor_steps = 30;
  // A controlled vehicle at a standstill (slower than kStandstillSpeedMps) whose policy asks for
  // less than this acceleration is held: it brakes to 0 and does not turn. The paper's unicycle
  // turns in place at speed 0, and the policy's small actions at a standstill otherwise creep and
  // rotate parked cars over the 8 s closed loop into the cars beside them and across the kerb
  // (on val, 50 of its 146 collisions were two parked policy-driven cars). A rule of the
  // controller, not of the policy: training, the planners' IMAP predictor and the fast step run
  // the raw policy. 0: off, the raw policy here too.
  double standstill_accel_mps2 = 0.5;
  static constexpr double kStandstillSpeedMps = 0.2;  // as IDM's parked speed
};

class ImapController final : public Controller {
 public:
  explicit ImapController(const ControllerParams& params);
  explicit ImapController(const ImapControllerConfig& config);

  std::string name() const override { return "imap"; }
  void reset(const WorldView& world, std::span<const int> agents, std::uint64_t seed) override;
  void act(const WorldView& world, std::span<const int> agents, std::span<Action> out) override;

  // For tests and tools.
  const LoadedModel& model() const { return *model_; }
  const ImapControllerConfig& config() const { return config_; }
  int max_agents() const { return max_agents_; }
  double agent_radius_m() const { return agent_radius_m_; }
  // Track indices of the current policy scene (centre first) and its frame and anchor step.
  const std::vector<int>& scene_agents() const { return slots_; }
  const Se2& frame() const { return frame_; }
  int anchor_step() const { return anchor_step_; }
  int anchors() const { return anchors_; }  // windows started since reset (1 after reset)

 private:
  void anchor(const WorldView& world, int step);
  // The state of track i at log step t (executed after the start step, logged before), written
  // in the current frame; false when the agent is absent then.
  bool state_at(const WorldView& world, int i, int t, float* out) const;
  void feed(const WorldView& world, int step);  // one batched policy step at `step`

  ImapControllerConfig config_;
  std::shared_ptr<const LoadedModel> model_;
  ImapNet net_{nullptr};
  int max_agents_ = 16;
  double agent_radius_m_ = 50.0;

  // Episode state.
  std::vector<int> controlled_;           // as given at reset
  std::vector<std::uint8_t> is_controlled_;  // per track
  std::vector<learning::MapSegment> segments_;      // of the episode's scenario
  std::vector<int> slots_;                // policy scene: track index per slot
  std::vector<int> slot_of_;              // per track: slot or -1
  Se2 frame_;
  int anchor_step_ = 0;
  int anchors_ = 0;
  int last_step_ = -1;                    // last step fed through the policy
  torch::Tensor attr_, hidden_, actions_;  // [1, A, 6], [1, A, H], [1, A, 2] (of last_step_)
  MapEncoding map_;
  std::optional<torch::Generator> generator_;
};

}  // namespace imapsim::imap
