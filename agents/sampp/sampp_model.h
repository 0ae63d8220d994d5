#pragma once
// SAMPP* baseline: a re-implementation of Mercat et al. 2020, "Multi-head attention for
// multi-modal joint vehicle motion forecasting" (ICRA 2020), in single mode, as the paper's
// prediction baseline (Table 1), and SAMPP*(plan), also given the ego's ground-truth future.
//
// Architecture (batched [B, A, ...], float masks 1 = real, 0 = padding/invalid):
//   per step of the 1 s history (history_steps + 1 = 11 steps):
//     x_t = ReLU(Linear(11 -> embed)([x/50, y/50, cos, sin, v/10, length/5, width/5, type one-hot]))
//     (h, c) = LSTMCell(embed -> hidden)(x_t, (h, c)), kept unchanged where the agent is invalid
//   plan variant: ego future [x/50, y/50, cos, sin, v/10, valid] x horizon (steps current+1 ..)
//     -> MLP (6 * horizon -> hidden -> hidden), added through Linear(hidden -> hidden) to every
//     agent's token before the attention (Trajectron++-style conditioning)
//   token = h (+ plan); multi-head self-attention across the agents present at the current step
//     (keys masked: an absent agent influences no one); ctx = LayerNorm(token + attention)
//   decoder: LSTMCell(2 hidden -> hidden) run `horizon` steps on the constant input
//     [token, ctx], its state starting at (ctx, 0); Linear(hidden -> 2) gives the per-step
//     displacement in the agent's frame at the current step (metres / step_scale_m), rotated to
//     the window frame and cumulated from the current position.
//
// Choices where Mercat et al. / the IMAP paper are vague or do not apply:
//   - single mode, so no mixture heads and no NLL: positions are regressed with a masked Huber
//     loss (as the IMAP trainer), no heading output (the loss is on positions only).
//   - inputs are the same normalised state + attribute features as the IMAP policy (not
//     position-only), with the same scales (taken from ImapConfig), so both models see the same
//     information; no map (SAMPP uses none).
//   - one attention layer (4 heads) over encoder outputs, with a residual and LayerNorm;
//     Mercat stack attention on the encodings the same way before an LSTM decoder.
//   - displacements in the agent's own frame: the decoder then does not have to learn every
//     rotation of the window frame (cheap and helps a short training run). The history itself
//     stays in the window frame (as the IMAP policy's inputs).
//   - the plan encoding is an MLP over the whole ego future, added to every agent's context
//     before the attention (the paper says only "similar to Trajectron++"); the ego's own rows
//     get no loss. predict_positions returns the given plan for the ego (where valid), since
//     the ego's future is an input and not a prediction of this variant.
// Sizes are small so that 3 epochs over 9,843 windows take about 15 min on one core.
#include <optional>
#include <string>
#include <string_view>

#include <torch/torch.h>

#include "agents/imap/imap_model.h"

namespace imapsim::sampp {

enum class SamppVariant { kPlain, kPlan };
std::string_view to_string(SamppVariant v);                        // "sampp", "sampp_plan"
std::optional<SamppVariant> parse_sampp_variant(std::string_view name);

struct SamppConfig {
  SamppVariant variant = SamppVariant::kPlain;
  int embed = 32;   // per-step input embedding
  int hidden = 64;  // encoder, attention, plan and decoder width
  int heads = 4;    // attention heads (hidden % heads == 0)
  int history_steps = 10;  // the encoder reads steps current - history_steps .. current
  int horizon = 30;        // predicted future steps (3 s)
  // Input normalisation: the IMAP policy's scales, so both models see the same features.
  double position_scale_m = imap::ImapConfig{}.position_scale_m;
  double speed_scale_mps = imap::ImapConfig{}.speed_scale_mps;
  double size_scale_m = imap::ImapConfig{}.size_scale_m;
  double step_scale_m = 1.0;  // decoder output unit (metres per step)
  double dt_s = imap::ImapConfig{}.dynamics.dt_s;  // step length (constant-velocity reference in the metrics)
};

class SamppNetImpl : public torch::nn::Module {
 public:
  explicit SamppNetImpl(const SamppConfig& config);
  const SamppConfig& config() const { return config_; }

  // states [B, A, T, 5] = [x, y, cos, sin, v] (window frame, metres, m/s), valid [B, A, T],
  // attr [B, A, 6]; the history is read at steps current - history_steps .. current (those
  // before step 0 are skipped). ego_future [B, horizon, 5] and ego_future_valid [B, horizon]
  // are required for the plan variant and ignored otherwise.
  // Returns positions [B, A, horizon, 2] at steps current + 1 .. current + horizon.
  torch::Tensor forward(const torch::Tensor& states, const torch::Tensor& valid, const torch::Tensor& attr,
                        int current, const torch::Tensor& ego_future = {},
                        const torch::Tensor& ego_future_valid = {});

 private:
  torch::Tensor features(const torch::Tensor& s, const torch::Tensor& attr) const;
  torch::Tensor attention(const torch::Tensor& token, const torch::Tensor& mask);

  SamppConfig config_;
  torch::nn::Linear in_{nullptr};
  torch::nn::LSTMCell enc_{nullptr};
  torch::nn::Linear plan1_{nullptr}, plan2_{nullptr}, plan_ctx_{nullptr};
  torch::nn::Linear qkv_{nullptr}, att_out_{nullptr};
  torch::nn::LayerNorm ln_{nullptr};
  torch::nn::LSTMCell dec_{nullptr};
  torch::nn::Linear out_{nullptr};
};
TORCH_MODULE(SamppNet);

}  // namespace imapsim::sampp
