#pragma once
// An inference-only implementation of ImapNetImpl::step (imap_model.cc) on the module's own
// parameters, for both architectures (the local modules live in fast_step_local.cc). ImapNetImpl::step runs it by itself when autograd is off (NoGradGuard or
// InferenceMode) and the inputs are CPU float32; with autograd on (training) the LibTorch-op
// path runs, unchanged. Same maths, same weights, outputs equal to ~1e-6 (a few sums run in
// another order); tests/agents/imap/fast_step_test.cc holds it to 1e-5.
//
// Why it exists next to the torch::nn modules: at inference the module's step is dominated by
// the overhead of many small ops, not by arithmetic (LibTorch profiler, 128 scenes x 8 agents,
// map variant):
//   - IntentAttention and MapAttention are batched matmuls of tiny matrices (2048 of 8 x 4 x 8,
//     128 of 8 x 64 x 64) that 1.13's CPU bmm runs as a loop of per-matrix tensor ops (about 770
//     select and addmm_ calls per step);
//   - the InterGNN's [B, A, A, 32] edge tensors are written and read by about 13 elementwise
//     passes per iteration;
//   - every op runs on one thread (GEMMs go to BLAS, whose threads torch does not control).
// Everything in a policy step is independent between scenes, so here the whole step runs in one
// at::parallel_for over chunks of scenes (torch's intra-op threads; each chunk calls
// single-threaded BLAS on its own rows), with no per-op dispatch inside: every linear layer is
// one GEMM on the chunk's rows (fast_gemm.h; bias first, beta = 1, as ATen's addmm), each edge update
// one GEMM plus one fused loop (per-node terms, bias, ReLU, damping), each message one GEMM plus
// one fused loop (ReLU, mask, mean over neighbours, damping); the edge encoder is applied per
// node (W (p_j - p_i) / s = P_j - P_i, P = p W^T / s); attention (16 heads x 8 agents, and over
// the map) is two GEMMs or plain loops per scene with the softmax in place; the GRU input is
// projected per input block (no 192-wide concatenation).
//
// Weights: the module's parameters are the only weights. The fast step reads them in place on
// every call (column blocks of a weight are addressed with BLAS leading dimensions, the feature
// scales are applied to the inputs as agent_features does), so it keeps no copies that an
// optimizer step, load or copy_ could leave stale (LibTorch's C++ optimizers write through
// Tensor::data(), which does not even bump the parameter's version counter). The one exception
// is FastImapStep::TransposedWeights below: a copy that lives for one inference rollout only.
//
// Results depend on the batch split between threads only through BLAS's summation order; for a
// given batch and torch thread count they are deterministic.
#include <memory>
#include <optional>

#include <torch/torch.h>

#include "agents/imap/imap_model.h"

namespace imapsim::imap {

// Stateless: a friend of ImapNetImpl that reads its parameters. Thread-safe.
class FastImapStep {
 public:
  // True when the fast step handles this config and these inputs: CPU float32 tensors of the
  // shapes ImapNetImpl::step documents (any strides), contiguous float32 CPU parameters,
  // embed <= 256. Says nothing about the grad mode (ImapNetImpl::step checks that).
  static bool supports(const ImapNetImpl& net, const torch::Tensor& states, const torch::Tensor& attr,
                       const torch::Tensor& mask, const torch::Tensor& hidden, const MapEncoding& map);

  // ImapNetImpl::step's outputs, or nullopt when !supports(...). Never records autograd history.
  static std::optional<PolicyStep> try_step(const ImapNetImpl& net, const torch::Tensor& states,
                                            const torch::Tensor& attr, const torch::Tensor& mask,
                                            const torch::Tensor& hidden, const MapEncoding& map);

  // While one lives, fast steps of `net` on the calling thread read every linear layer's weight
  // from one transposed copy made when it opened, instead of transposing the weight inside each
  // product (fast_gemm.h): at one or two scenes per step (IBR-MPC's rollouts) those
  // transpositions cost about as much as the products. Only for a run of steps in which nothing
  // writes the parameters: rollout() and encode_history() open one per call with autograd off, so
  // no copy outlives the call that made it. A no-op without the AVX-512 kernels or for a network
  // the fast step does not handle; scopes nest, the innermost for a network wins.
  class TransposedWeights {
   public:
    explicit TransposedWeights(const ImapNetImpl& net);
    ~TransposedWeights();
    TransposedWeights(const TransposedWeights&) = delete;
    TransposedWeights& operator=(const TransposedWeights&) = delete;
    bool active() const { return state_ != nullptr; }

    struct State;

   private:
    std::unique_ptr<State> state_;
  };

 private:
  struct Weights;
  static bool weights_supported(const ImapNetImpl& net);
  static Weights weights_of(const ImapNetImpl& net);
};

// Wall time per stage of the fast step on the calling thread, for the policy benchmark's profile
// mode: accumulated only while set_fast_step_profile has given this thread a non-null target.
struct FastStepProfile {
  static constexpr int kStages = 14;
  // 0-5: the paper's architecture's interaction and map stages; 6-7 both; 8-13 the local one's.
  static constexpr const char* kNames[kStages] = {"intent qkv gemm", "edge update", "message",
                                                  "intent attention", "map attention", "gru input gemms",
                                                  "gru", "head",
                                                  "local skip path", "local pair geometry", "local inter gnn",
                                                  "local intent", "local map geometry", "local map attention"};
  double ms[kStages] = {};
};
void set_fast_step_profile(FastStepProfile* profile);

}  // namespace imapsim::imap
