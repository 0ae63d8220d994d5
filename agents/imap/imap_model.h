#pragma once
// The IMAP policy network (paper section 3.2 and appendix B; DESIGN.md section 4):
//   InterGNN (physical interaction, two damped message-passing iterations)
//   IntentAttention (16-head dot-product attention over the agents' GRU hidden states)
//   MapGNN (VectorNet-style polyline encoder, run once per scene) + MapAttention (single head,
//   queried by the InterGNN output)
//   -> concatenation (3 x 64 = 192) -> GRU cell (192 -> 64) -> MLP [64, 64, 64, 2] with tanh
//   -> squashed Gaussian over (accel, yaw rate), scaled to the unicycle bounds.
// Everything is batched as [B, A, ...] with float masks (1 = real, 0 = padding/invalid); a
// masked agent or polyline influences no one.
#include <optional>
#include <string>
#include <string_view>

#include <torch/torch.h>

#include "env/dynamics.h"
#include "env/road_graph.h"
#include "env/scenario.h"
#include "learning/scene_tensors.h"

namespace imapsim::imap {

// Ablation variants of the paper's Table 1. kMap is the full model; "+NLLS" is kMap trained
// with NLLS perturbations (a training option, not a different network).
//   kNoInteract: no InterGNN, IntentAttention or map. A per-agent encoder (Linear 11->192,
//                ReLU, Linear 192->192, ReLU) takes their place so the GRU input stays 192.
//   kInteract:   InterGNN + IntentAttention; the 64 map inputs of the GRU are zeros.
//   kMap:        InterGNN + IntentAttention + MapGNN/MapAttention.
enum class Variant { kNoInteract, kInteract, kMap };
std::string_view to_string(Variant v);
// Accepts "no_interact", "interact", "map" (and "map_nlls", which sets *nlls to true).
std::optional<Variant> parse_variant(std::string_view name, bool* nlls = nullptr);

// Agent node input: normalised state (5) + attributes (learning/scene_tensors.h).
inline constexpr int kAgentFeatureDim = 5 + learning::kAgentAttrDim;
static_assert(kAgentFeatureDim == 11);
// Local InterGNN edge features of agent j seen from agent i (receiver frame):
// [dx g / 10, dy g / 10, relative velocity x / 10, y / 10, cos, sin of the relative heading,
//  exp(-d / 10), ahead-in-lane] with g = 1 / (1 + d / 20), which bounds the offsets at 2, and
// ahead-in-lane = exp(-dy^2 / 4) exp(-dx / 20) for dx > 0 (0 behind).
inline constexpr int kEdgeFeatureDim = 8;
// Local MapAttention geometry of segment l for agent i, from the segment's nearest point q and
// its direction u in the agent's frame: [tanh(qx / 20), tanh(qy / 5), ux, uy, exp(-|q| / 5)].
inline constexpr int kMapGeometryDim = 5;

struct ImapConfig {
  Variant variant = Variant::kMap;
  int hidden = 64;        // GRU hidden size (paper: 64)
  int gnn_width = 32;     // InterGNN node and edge width (N_n: 64 -> 32, N_e: 96 -> 32)
  int embed = 64;         // width of each of the three GRU inputs (3 x 64 = 192)
  int intent_heads = 16;  // IntentAttention heads (paper: 16)
  int gnn_iterations = 2;
  double damping = 0.5;   // n <- (1 - damping) n + damping n' (Krasnoselskii-Mann mixing)
  // Input normalisation (features are divided by these; stored in the model header).
  double position_scale_m = 50.0;
  double edge_scale_m = 10.0;
  double speed_scale_mps = 10.0;
  double size_scale_m = 5.0;
  double init_log_std = -1.0;  // of the Gaussian before squashing (sampling mode only)
  // The local architecture (DESIGN section 4, "where the paper is silent"; ARCHITECTURE in
  // agents/imap/README.md): InterGNN edges in the receiver's frame (offset, relative velocity
  // and heading, bounded distance features) aggregated by attention with a distance prior and
  // no self loop; a learnt distance prior per IntentAttention head; MapAttention over
  // agent-relative geometry (the nearest point of each segment in the agent's frame, its lane
  // direction) with a distance prior; and the No Interact. encoder as a skip path in every
  // variant, so each interaction variant contains No Interact. exactly (the interaction
  // outputs are added to it). false: the paper's letter, as the first shipped models.
  bool local = false;
  double agent_prior_m = 10.0;  // distance prior of the InterGNN aggregation and intent heads
  double map_prior_m = 5.0;     // distance prior of MapAttention
  DynamicsConfig dynamics;     // action bounds and dt of the unicycle the policy drives
};

// The map encoded once per scene.
struct MapEncoding {
  torch::Tensor embedding;  // [B, L, embed]; empty tensor for variants without map
  torch::Tensor mask;       // [B, L] float
  // MapAttention keys and values, projected once per scene (not once per policy step).
  torch::Tensor key, value;  // [B, L, embed]
  // Local architecture only: the raw points (policy frame, metres), their unit directions and
  // validity, for the agent-relative geometry of every step.
  torch::Tensor points, dirs;  // [B, L, P, 2]
  torch::Tensor point_mask;    // [B, L, P]
  torch::Tensor points_xy;     // points as contiguous float32, for the nearest-point search
};

// Diagnostics of the local MapAttention, accumulated while a pointer is set (evaluation only).
struct AttentionStats {
  double map_entropy = 0.0;          // sum over counted agents of the attention entropy (nats)
  double map_uniform_entropy = 0.0;  // sum of log(number of valid segments): the uniform limit
  double map_top_weight = 0.0;       // sum of the largest weight
  double map_top_within_2m = 0.0;    // count whose top segment has a point within 2 m of the agent
  long map_agents = 0;               // moving vehicles counted (present, > 1 m/s)
};

struct PolicyStep {
  torch::Tensor mu;      // [B, A, 2] Gaussian mean before squashing
  torch::Tensor hidden;  // [B, A, hidden] next GRU state (unchanged where the agent is masked)
};

enum class ActionMode { kMean, kSample };

class FastImapStep;  // agents/imap/fast_step.h

class ImapNetImpl : public torch::nn::Module {
 public:
  explicit ImapNetImpl(const ImapConfig& config);

  const ImapConfig& config() const { return config_; }

  // points [B, L, P, kMapPointDim] in the policy frame (metres), point_mask [B, L, P].
  // Polylines with no valid point are masked out.
  MapEncoding encode_map(const torch::Tensor& points, const torch::Tensor& point_mask);

  // One policy step. states [B, A, 5] (metres, m/s), attr [B, A, kAgentAttrDim],
  // mask [B, A] (1 = agent present at this step), hidden [B, A, hidden].
  // With autograd off (torch::NoGradGuard or c10::InferenceMode) and CPU float32 inputs this
  // runs the inference-only implementation of fast_step.h (same maths and parameters, outputs
  // equal to ~1e-6, 1.3-2x faster); otherwise, and always with autograd on, torch_step.
  PolicyStep step(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& mask,
                  const torch::Tensor& hidden, const MapEncoding& map);
  // The step in LibTorch ops, whatever the grad mode: what step runs for training; exposed for
  // the tests and benchmarks that compare the two paths.
  PolicyStep torch_step(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& mask,
                        const torch::Tensor& hidden, const MapEncoding& map);
  // True when step would run the fast path on these inputs in the current grad mode.
  bool uses_fast_step(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& mask,
                      const torch::Tensor& hidden, const MapEncoding& map) const;

  // Squashed Gaussian: mean mode tanh(mu) * bounds; sample mode tanh(mu + std * eps) * bounds
  // with eps from `generator` (reparametrised, so gradients flow through both).
  torch::Tensor action(const torch::Tensor& mu, ActionMode mode,
                       std::optional<torch::Generator> generator = std::nullopt) const;

  torch::Tensor zero_hidden(long batch, long agents) const;

  // While set, each local MapAttention evaluation adds its statistics here (no gradient).
  void set_attention_stats(AttentionStats* stats) { stats_ = stats; }

 private:
  struct PairGeometry {
    torch::Tensor features;  // [B, i, j, kEdgeFeatureDim] agent j seen from agent i
    torch::Tensor distance;  // [B, i, j] metres
    torch::Tensor neighbour; // [B, i, j] 1 where j != i and both are present
  };
  // Flat row index into points.view({-1, 2}) of each (b, agent, segment)'s nearest valid point.
  torch::Tensor nearest_point_rows(const MapEncoding& map, const torch::Tensor& states) const;
  PairGeometry pair_geometry(const torch::Tensor& states, const torch::Tensor& mask) const;
  torch::Tensor local_inter_gnn(const torch::Tensor& feats, const PairGeometry& geo);
  torch::Tensor local_map_attention(const torch::Tensor& query, const torch::Tensor& states,
                                    const torch::Tensor& mask, const MapEncoding& map);
  void record_map_stats(const torch::Tensor& weights, const torch::Tensor& distance, const torch::Tensor& states,
                        const torch::Tensor& mask, const torch::Tensor& segment_mask);
  torch::Tensor local_input(const torch::Tensor& s, const torch::Tensor& feats, const torch::Tensor& mask,
                            const torch::Tensor& hidden, const MapEncoding& map);

  torch::Tensor agent_features(const torch::Tensor& states, const torch::Tensor& attr) const;
  torch::Tensor damped_edge_update(const torch::Tensor& n, const torch::Tensor& e);
  torch::Tensor node_messages(const torch::Tensor& n, const torch::Tensor& e);
  torch::Tensor inter_gnn(const torch::Tensor& states, const torch::Tensor& feats,
                          const torch::Tensor& mask);
  // distance [B, A, A] (local architecture): adds each head's distance prior to its logits.
  torch::Tensor intent_attention(const torch::Tensor& hidden, const torch::Tensor& mask,
                                 const torch::Tensor& distance = {});
  torch::Tensor map_attention(const torch::Tensor& query, const MapEncoding& map);

  ImapConfig config_;
  // no_interact
  torch::nn::Linear solo1_{nullptr}, solo2_{nullptr};
  // InterGNN
  torch::nn::Linear node_enc_{nullptr}, edge_enc_{nullptr}, edge_net_{nullptr}, node_net_{nullptr},
      gnn_dec_{nullptr};
  // IntentAttention
  torch::nn::Linear intent_qkv_{nullptr}, intent_out_{nullptr};
  // MapGNN (3 subgraph layers + global self-attention) and MapAttention
  torch::nn::Linear sub1_{nullptr}, sub2_{nullptr}, sub3_{nullptr};
  torch::nn::LayerNorm sub_ln1_{nullptr}, sub_ln2_{nullptr}, sub_ln3_{nullptr};
  torch::nn::Linear global_qkv_{nullptr};
  torch::nn::Linear map_q_{nullptr}, map_k_{nullptr}, map_v_{nullptr};
  // Local architecture: edge attention score, intent distance priors, map geometry terms.
  torch::nn::Linear edge_score_{nullptr};
  torch::Tensor intent_prior_;  // [heads]; prior slope softplus(intent_prior_) per agent_prior_m
  torch::nn::Linear map_geo1_{nullptr}, map_geo2_{nullptr}, map_geo_value_{nullptr};
  AttentionStats* stats_ = nullptr;
  // Recurrent policy
  torch::nn::GRUCell gru_{nullptr};
  torch::nn::Linear head1_{nullptr}, head2_{nullptr}, head3_{nullptr};
  torch::Tensor log_std_;
  torch::Tensor bounds_;  // [2]: max accel, max yaw rate
  // The inference path reads the parameters above directly (no copies to keep in sync).
  friend class FastImapStep;
};
TORCH_MODULE(ImapNet);

}  // namespace imapsim::imap
