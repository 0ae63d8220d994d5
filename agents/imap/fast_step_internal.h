#pragma once
// Private to agents/imap: what fast_step.cc (the paper's architecture) and fast_step_local.cc
// (the local one) share: in-place views of the module's linear layers, the GEMM helper, the
// step's inputs and outputs as raw pointers, and FastImapStep::Weights.
#include <algorithm>
#include <chrono>
#include <vector>

#include <torch/torch.h>

#include "agents/imap/avx512_switch.h"
#include "agents/imap/fast_gemm.h"
#include "agents/imap/fast_step.h"

namespace imapsim::imap {
namespace fast {

// The calling thread's profile (set_fast_step_profile), or null.
inline FastStepProfile*& profile_target() {
  thread_local FastStepProfile* target = nullptr;
  return target;
}

// Times consecutive stages of the calling thread into profile_target() (no-op when it is null).
class StageTimer {
 public:
  explicit StageTimer(int stage) : stage_(stage) {
    if (profile_target()) t0_ = std::chrono::steady_clock::now();
  }
  void next(int stage) {
    if (FastStepProfile* p = profile_target()) {
      const auto t = std::chrono::steady_clock::now();
      p->ms[stage_] += std::chrono::duration<double, std::milli>(t - t0_).count();
      t0_ = t;
    }
    stage_ = stage;
  }
  ~StageTimer() { next(stage_); }

 private:
  int stage_;
  std::chrono::steady_clock::time_point t0_;
};

// Scenes per inner block of a thread's chunk: bounds the scratch memory (about 4 MB per thread
// at the paper's sizes and 8 agents) whatever the batch, and keeps a block's edge tensors in cache.
inline constexpr long kBlockScenes = 64;
// Width of the policy head's hidden layers (fixed in ImapNetImpl's constructor).
inline constexpr long kHeadWidth = 64;
inline constexpr long kMaxEmbed = 256;

// A linear layer read in place: out = in W^T + bias with W the [n, k] block of a row-major
// weight whose rows are `ld` floats apart (a column block of a wider weight). Inside a
// FastImapStep::TransposedWeights scope, wt is W^T made at the scope's start ([k, n], dense).
struct Linear {
  const float* w = nullptr;
  long n = 0, k = 0, ld = 0;
  const float* bias = nullptr;  // [n] or null
  const float* wt = nullptr;
};

inline bool usable(const torch::Tensor& t) {
  return t.defined() && t.device().is_cpu() && t.scalar_type() == torch::kFloat32 && t.is_contiguous();
}

// Columns [c0, c0 + k) of weight [n, K] (and its bias, or none).
inline Linear block(const torch::Tensor& w, long c0, long k, const torch::Tensor& bias = {}) {
  return {w.data_ptr<float>() + c0, w.size(0), k, w.size(1), bias.defined() ? bias.data_ptr<float>() : nullptr};
}
inline Linear whole(const torch::nn::Linear& l) { return block(l->weight, 0, l->weight.size(1), l->bias); }

// out[r, :] (=|+=) in[r, :] W^T (+ bias) for `rows` rows; like ATen's addmm: the bias is written
// first and the product added with beta = 1.
inline void linear(long rows, const float* in, long ld_in, const Linear& l, float* out, long ld_out,
                   bool accumulate = false) {
  float beta = accumulate ? 1.0f : 0.0f;
  if (!accumulate && l.bias) {
    for (long r = 0; r < rows; ++r) std::copy(l.bias, l.bias + l.n, out + r * ld_out);
    beta = 1.0f;
  }
  // With the transposed copy the product is the kernel gemm_nt runs after its own transposition
  // (so the same bits wherever gemm_nt would transpose); without the AVX-512 kernels, BLAS on W.
  if (l.wt && avx512_kernels_enabled()) return gemm_nn(rows, l.n, l.k, in, ld_in, l.wt, l.n, beta, out, ld_out);
  gemm_nt(rows, l.n, l.k, in, ld_in, l.w, l.ld, beta, out, ld_out);
}

inline void relu_inplace(float* x, long n) {
  for (long k = 0; k < n; ++k) x[k] = std::max(x[k], 0.0f);
}

// One scene's MapAttention output out [a, e] = weights [a, l] x values [l, e]; zeros and false
// when the scene has no valid segment (map_mask [l] all 0), as the torch path's `any` factor.
inline bool weighted_map_values(const float* weights, const float* values, const float* map_mask, long a, long l,
                                long e, float* out) {
  float any = 0;
  for (long k = 0; k < l; ++k) any += map_mask[k];
  if (!(any > 0)) {
    std::fill(out, out + a * e, 0.0f);
    return false;
  }
  gemm_nn(a, e, l, weights, l, values, e, 0.0f, out, e);
  return true;
}

// Bump allocation from a thread's scratch vector (sized once per block).
// Why the fast step's scratch is thread_local (unlike env/, which passes a StepWorkspace): the
// step runs inside at::parallel_for on LibTorch's worker threads, and one network may be stepped
// by several episodes at once (`eval planning --jobs`), so a scratch owned by the network would
// need a lock and one owned by the caller cannot reach the workers. The buffers hold nothing
// between calls (every value is written before it is read), so results never depend on them.
class Scratch {
 public:
  Scratch(std::vector<float>& storage, std::size_t need) {
    if (storage.size() < need) storage.resize(need);
    next_ = storage.data();
  }
  float* take(long n) {
    float* p = next_;
    next_ += n;
    return p;
  }

 private:
  float* next_;
};

struct Io {
  const float *states, *attr, *mask, *hidden, *key, *value, *map_mask;
  long polylines;
  float *hidden_out, *mu;
  // Local architecture's map geometry: points and directions [B, L, P, 2], point mask [B, L, P].
  const float *points = nullptr, *dirs = nullptr, *point_mask = nullptr;
  long points_per_segment = 0;
};

}  // namespace fast

struct FastImapStep::Weights {
  using Linear = fast::Linear;
  using Io = fast::Io;
  ImapConfig c;
  Linear solo1, solo2, node_enc, edge_i, edge_j, edge_e, node_n, node_e, dec, qkv, intent_out, map_q;
  Linear ih_inter, ih_intent, ih_map, hh, head1, head2, head3;
  const float *edge_enc_w = nullptr, *edge_enc_b = nullptr, *edge_b = nullptr, *node_b = nullptr;
  // Local architecture: GRU input weights over the whole skip-path input (with the bias; the
  // three module blocks above then carry none), the [g, 8] edge encoder, the edge score, the
  // intent heads' distance slopes softplus(intent_prior) and the map geometry layers.
  Linear ih_all, edge_enc, map_geo1, map_geo2, map_geo_value;
  const float *edge_score_w = nullptr, *edge_score_b = nullptr;
  std::vector<float> intent_slope;

  // Every Linear member above, for the transposed-weights scope.
  template <typename F>
  void for_each_linear(F&& f) {
    for (Linear* l : {&solo1, &solo2, &node_enc, &edge_i, &edge_j, &edge_e, &node_n, &node_e, &dec, &qkv,
                      &intent_out, &map_q, &ih_inter, &ih_intent, &ih_map, &hh, &head1, &head2, &head3, &ih_all,
                      &edge_enc, &map_geo1, &map_geo2, &map_geo_value})
      if (l->w) f(*l);
  }

  void run_chunk(const Io& io, long s0, long s1, long a) const;
  void damped_edge_update(long scenes, long a, const float* n, float* e, float* ni, float* nj, float* pre) const;
  void inter_gnn(const Io& io, long s0, long scenes, long a, const float* x, float* out, float* nodes, float* e,
                 float* pre) const;
  // distance [scenes, a, a] (local: subtracted per head as intent_slope[h] * d / agent_prior_m)
  // or null (the paper's letter).
  void intent_attention(const Io& io, long s0, long scenes, long a, const float* qkv, float* logits, float* out,
                        const float* distance = nullptr) const;
  void map_attention(const Io& io, long s0, long scenes, long a, const float* q, float* logits, float* out) const;
  // fast_step_local.cc: the GRU input gi [rows, 3 hidden] of the local architecture from the
  // scaled, masked node inputs x [rows, 11].
  void local_input(const Io& io, long s0, long scenes, long a, const float* x, float* gi) const;
};

}  // namespace imapsim::imap
