#pragma once
// An inference-only implementation of ImapNetImpl::step (agents/imap/imap_model.cc) on the
// same parameters, measured next to it by imapsim_bench_imap_policy: the candidate for the
// model's no-grad path (agents/imap/imap_model.cc is owned elsewhere; this file shows the change
// and its gain, and the benchmark checks that its outputs equal the model's to 1e-5 before
// timing). Same maths, same weights; what changes is how it runs:
//   - Where the model's step spends its time (LibTorch profiler, 128 x 8, map): IntentAttention
//     and MapAttention are batched matmuls of tiny matrices (2048 of 8 x 4 x 8, 128 of 8 x 64 x 64)
//     that 1.13's CPU bmm runs as a loop of per-matrix tensor ops (about 770 select and addmm_
//     calls per step); the InterGNN's [B, A, A, 32] edge tensors are written and read by about 13
//     elementwise passes per iteration; and every op runs on one thread (GEMMs go to BLAS, whose
//     threads torch does not control).
//   - Everything in a policy step is independent between scenes, so here the whole step runs in
//     one at::parallel_for over chunks of scenes (torch's intra-op threads; each chunk calls
//     single-threaded BLAS on its own rows), with no tensor ops inside: every linear layer is one
//     cblas_sgemm on the chunk's rows (bias first, beta = 1, as ATen's addmm), each edge update
//     one GEMM plus one fused loop (per-node terms, bias, ReLU, damping), each message one GEMM
//     plus one fused loop (ReLU, mask, mean over neighbours, damping); the edge encoder is
//     applied per node (W (p_j - p_i) / s = P_j - P_i, P = p W^T / s); attention (16 heads x 8
//     agents, and over the map) is two GEMMs or plain loops per scene with the softmax in place;
//     IntentAttention's output projection is folded into the GRU's input weights (both linear)
//     and the GRU input is projected per input block (no 192-wide concatenation).
// Rounding differs from the model (a few sums in another order): outputs agree to ~1e-6.
#include <cblas.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <ATen/Parallel.h>
#include <torch/torch.h>

#include "agents/imap/imap_model.h"
#include "env/core/error.h"

namespace imapsim::imap::bench {

// Per-stage wall time of the calling thread (for the benchmark's profile mode).
struct StageTimes {
  double ms[8] = {};
  static constexpr const char* kNames[8] = {"intent qkv gemm", "edge update", "message", "intent attention",
                                            "map attention", "gru input gemms", "gru", "head"};
};
inline thread_local StageTimes stage_times;

class StageTimer {
 public:
  explicit StageTimer(int stage) : stage_(stage), t0_(std::chrono::steady_clock::now()) {}
  void next(int stage) {
    const auto t = std::chrono::steady_clock::now();
    stage_times.ms[stage_] += std::chrono::duration<double, std::milli>(t - t0_).count();
    stage_ = stage, t0_ = t;
  }
  ~StageTimer() { next(0); }

 private:
  int stage_;
  std::chrono::steady_clock::time_point t0_;
};

class FastImapStep {
 public:
  explicit FastImapStep(ImapNet& net) : c_(net->config()) {
    torch::NoGradGuard g;
    auto p = net->named_parameters();
    auto get = [&](const std::string& name) { return p[name].detach().clone().contiguous(); };
    const int e = c_.embed, gw = c_.gnn_width;
    variant_ = c_.variant;
    // agent_features scales [x, y, cos, sin, v, length, width, type] by these before the first
    // layer: folded into its weight columns.
    auto scale = torch::tensor({1.0 / c_.position_scale_m, 1.0 / c_.position_scale_m, 1.0, 1.0,
                                1.0 / c_.speed_scale_mps, 1.0 / c_.size_scale_m, 1.0 / c_.size_scale_m, 1.0, 1.0,
                                1.0, 1.0},
                               torch::kFloat32);
    auto w_ih = get("gru.weight_ih");  // [3H, 3e]: columns for inter | intent | map
    b_ih_ = get("gru.bias_ih");
    if (variant_ == Variant::kNoInteract) {
      solo1_ = {(get("solo1.weight") * scale).contiguous(), get("solo1.bias")};
      solo2_ = {get("solo2.weight"), get("solo2.bias")};
      ih_inter_ = {w_ih, b_ih_};
    } else {
      node_enc_ = {(get("node_enc.weight") * scale).contiguous(), get("node_enc.bias")};
      edge_enc_w_ = (get("edge_enc.weight") / c_.edge_scale_m).contiguous();  // [g, 2]
      edge_enc_b_ = get("edge_enc.bias");
      auto we = get("edge_net.weight");  // [g, 3g]: columns for n_i, n_j, e_ij
      edge_i_ = {we.narrow(1, 0, gw).contiguous(), {}};
      edge_j_ = {we.narrow(1, gw, gw).contiguous(), {}};
      edge_e_ = {we.narrow(1, 2 * gw, gw).contiguous(), {}};
      edge_b_ = get("edge_net.bias");
      auto wn = get("node_net.weight");  // [g, 2g]: columns for n_j, e_ij
      node_n_ = {wn.narrow(1, 0, gw).contiguous(), {}};
      node_e_ = {wn.narrow(1, gw, gw).contiguous(), {}};
      node_b_ = get("node_net.bias");
      dec_ = {get("gnn_dec.weight"), get("gnn_dec.bias")};
      qkv_ = {get("intent_qkv.weight"), get("intent_qkv.bias")};
      // W_ih[:, intent] (W_o o + b_o) = (W_ih[:, intent] W_o) o + W_ih[:, intent] b_o.
      auto w_ih_intent = w_ih.narrow(1, e, e);
      auto w_o = get("intent_out.weight"), b_o = get("intent_out.bias");
      ih_intent_ = {torch::matmul(w_ih_intent, w_o).contiguous(), {}};
      ih_inter_ = {w_ih.narrow(1, 0, e).contiguous(), (b_ih_ + torch::matmul(w_ih_intent, b_o)).contiguous()};
      ih_map_ = {w_ih.narrow(1, 2 * e, e).contiguous(), {}};
    }
    if (variant_ == Variant::kMap) map_q_ = {get("map_q.weight"), get("map_q.bias")};
    hh_ = {get("gru.weight_hh"), get("gru.bias_hh")};
    head1_ = {get("head1.weight"), get("head1.bias")};
    head2_ = {get("head2.weight"), get("head2.bias")};
    head3_ = {get("head3.weight"), get("head3.bias")};
  }

  // Same contract as ImapNetImpl::step; call under NoGradGuard or InferenceMode.
  PolicyStep step(const torch::Tensor& states_in, const torch::Tensor& attr_in, const torch::Tensor& mask_in,
                  const torch::Tensor& hidden_in, const MapEncoding& map) const {
    const long b = states_in.size(0), a = states_in.size(1), hd = c_.hidden;
    const auto states = states_in.contiguous(), attr = attr_in.contiguous(), mask = mask_in.contiguous();
    const auto hidden = hidden_in.contiguous();
    const bool use_map = variant_ == Variant::kMap && map.embedding.defined();
    torch::Tensor key, value, map_mask;
    if (use_map) key = map.key.contiguous(), value = map.value.contiguous(), map_mask = map.mask.contiguous();
    PolicyStep out;
    out.hidden = torch::empty({b, a, hd});
    out.mu = torch::empty({b, a, 2});
    Io io{states.data_ptr<float>(), attr.data_ptr<float>(), mask.data_ptr<float>(), hidden.data_ptr<float>(),
          use_map ? key.data_ptr<float>() : nullptr, use_map ? value.data_ptr<float>() : nullptr,
          use_map ? map_mask.data_ptr<float>() : nullptr, use_map ? key.size(1) : 0,
          out.hidden.data_ptr<float>(), out.mu.data_ptr<float>()};
    // Needs the translation unit compiled with OpenMP (see imap_policy_bench.cmake).
    at::parallel_for(0, b, 1, [&](long s0, long s1) { run_chunk(io, s0, s1, a); });
    return out;
  }

 private:
  struct Linear {
    torch::Tensor w;  // [out, in] row-major, as torch::nn::Linear
    torch::Tensor bias;  // [out] or undefined
  };
  struct Io {
    const float *states, *attr, *mask, *hidden, *key, *value, *map_mask;
    long polylines;
    float *hidden_out, *mu;
  };

  // out[r, :] (=|+=) in[r, :] W^T (+ bias) for `rows` rows; like ATen's addmm: the bias is
  // written first and the product added with beta = 1.
  static void linear(long rows, const float* in, long ld_in, const Linear& l, float* out, long ld_out,
                     bool accumulate = false) {
    const long n = l.w.size(0), k = l.w.size(1);
    float beta = accumulate ? 1.0f : 0.0f;
    if (!accumulate && l.bias.defined()) {
      const float* bias = l.bias.data_ptr<float>();
      for (long r = 0; r < rows; ++r) std::copy(bias, bias + n, out + r * ld_out);
      beta = 1.0f;
    }
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, static_cast<int>(rows), static_cast<int>(n),
                static_cast<int>(k), 1.0f, in, static_cast<int>(ld_in), l.w.data_ptr<float>(), static_cast<int>(k),
                beta, out, static_cast<int>(ld_out));
  }

  void run_chunk(const Io& io, long s0, long s1, long a) const {
    const long scenes = s1 - s0, rows = scenes * a, hd = c_.hidden, e = c_.embed, g = c_.gnn_width;
    const long r0 = s0 * a;
    const long edges = rows * a;
    thread_local std::vector<float> scratch;
    std::size_t need = static_cast<std::size_t>(rows * (11 + 8 * g + 7 * e + 6 * hd + 2 * 64 + c_.intent_heads * a +
                                                        std::max(io.polylines, 1L)) + 2 * edges * g);
    if (scratch.size() < need) scratch.resize(need);
    float* next = scratch.data();
    auto take = [&](long n) { float* p = next; next += n; return p; };
    float* x = take(rows * 11);
    float* gi = take(rows * 3 * hd);
    float* gh = take(rows * 3 * hd);

    // Node inputs: [state, attributes], zero for masked agents.
    for (long r = 0; r < rows; ++r) {
      const float m = io.mask[r0 + r];
      for (long c = 0; c < 5; ++c) x[r * 11 + c] = io.states[(r0 + r) * 5 + c] * m;
      for (long c = 0; c < kAgentAttrDim; ++c) x[r * 11 + 5 + c] = io.attr[(r0 + r) * kAgentAttrDim + c] * m;
    }
    if (variant_ == Variant::kNoInteract) {
      float* t1 = take(rows * 3 * e);
      float* t2 = take(rows * 3 * e);
      linear(rows, x, 11, solo1_, t1, 3 * e);
      for (long k = 0; k < rows * 3 * e; ++k) t1[k] = std::max(t1[k], 0.0f);
      linear(rows, t1, 3 * e, solo2_, t2, 3 * e);
      for (long k = 0; k < rows * 3 * e; ++k) t2[k] = std::max(t2[k], 0.0f);
      linear(rows, t2, 3 * e, ih_inter_, gi, 3 * hd);
    } else {
      float* inter = take(rows * e);
      inter_gnn(io, s0, scenes, a, x, inter, take(rows * g * 8), take(edges * g), take(edges * g));
      StageTimer t(0);
      float* qkv = take(rows * 3 * e);
      float* att = take(rows * e);
      float* att_logits = take(rows * c_.intent_heads * a);
      linear(rows, io.hidden + r0 * hd, hd, qkv_, qkv, 3 * e);
      t.next(3);
      intent_attention(io, s0, scenes, a, qkv, att_logits, att);
      t.next(5);
      linear(rows, inter, e, ih_inter_, gi, 3 * hd);
      linear(rows, att, e, ih_intent_, gi, 3 * hd, true);
      if (io.key) {
        float* q = take(rows * e);
        float* mapped = take(rows * e);
        float* logits = take(rows * io.polylines);
        t.next(4);
        linear(rows, inter, e, map_q_, q, e);
        map_attention(io, s0, scenes, a, q, logits, mapped);
        t.next(5);
        linear(rows, mapped, e, ih_map_, gi, 3 * hd, true);
      }
    }
    // GRU cell in ATen's gru_cell order: r = s(gh_r + gi_r), z = s(gh_z + gi_z),
    // n = tanh(gi_n + gh_n r), h' = (h - n) z + n; masked agents keep h. Transcendentals run in
    // ATen's vectorised kernels on views of the chunk's buffers (scalar std::exp / std::tanh were
    // slower than the whole step).
    const float* h = io.hidden + r0 * hd;
    float* h_out = io.hidden_out + r0 * hd;
    StageTimer t(6);
    linear(rows, h, hd, hh_, gh, 3 * hd);
    {
      auto gi_t = torch::from_blob(gi, {rows, 3 * hd});
      auto gh_t = torch::from_blob(gh, {rows, 3 * hd});
      auto h_t = torch::from_blob(const_cast<float*>(h), {rows, hd});
      auto rz = gh_t.narrow(1, 0, 2 * hd).add_(gi_t.narrow(1, 0, 2 * hd)).sigmoid_();
      auto r = rz.narrow(1, 0, hd), z = rz.narrow(1, hd, hd);
      auto n = gi_t.narrow(1, 2 * hd, hd).add_(gh_t.narrow(1, 2 * hd, hd).mul_(r)).tanh_();
      auto h_new = (h_t - n).mul_(z).add_(n);
      auto m = torch::from_blob(const_cast<float*>(io.mask + r0), {rows, 1});
      torch::from_blob(h_out, {rows, hd}).copy_(torch::where(m > 0.5, h_new, h_t));
    }
    t.next(7);
    float* y1 = take(rows * 64);
    float* y2 = take(rows * 64);
    linear(rows, h_out, hd, head1_, y1, 64);
    torch::from_blob(y1, {rows * 64}).tanh_();
    linear(rows, y1, 64, head2_, y2, 64);
    torch::from_blob(y2, {rows * 64}).tanh_();
    linear(rows, y2, 64, head3_, io.mu + r0 * 2, 2);
  }

  // InterGNN on the chunk's scenes; x [rows, 11] masked node inputs, out [rows, embed].
  void inter_gnn(const Io& io, long s0, long scenes, long a, const float* x, float* out, float* nodes, float* e,
                 float* pre) const {
    const long rows = scenes * a, g = c_.gnn_width, r0 = s0 * a;
    const float keep = static_cast<float>(1.0 - c_.damping), mix = static_cast<float>(c_.damping);
    float* n = nodes;
    float* pw = nodes + rows * g;
    float* ni = nodes + 2 * rows * g;
    float* nj = nodes + 3 * rows * g;
    float* mj = nodes + 4 * rows * g;
    float* n_next = nodes + 5 * rows * g;
    linear(rows, x, 11, node_enc_, n, g);
    for (long k = 0; k < rows * g; ++k) n[k] = std::max(n[k], 0.0f);
    // Edge encoder per node: e_ij = relu(P_j - P_i + b), P = p W^T / edge_scale.
    const float* we = edge_enc_w_.data_ptr<float>();
    const float* be = edge_enc_b_.data_ptr<float>();
    for (long r = 0; r < rows; ++r)
      for (long c = 0; c < g; ++c) pw[r * g + c] = x[r * 11] * we[c * 2] + x[r * 11 + 1] * we[c * 2 + 1];
    for (long s = 0; s < scenes; ++s)
      for (long i = 0; i < a; ++i)
        for (long j = 0; j < a; ++j) {
          const float* pi = pw + (s * a + i) * g;
          const float* pj = pw + (s * a + j) * g;
          float* eij = e + ((s * a + i) * a + j) * g;
          for (long c = 0; c < g; ++c) eij[c] = std::max(pj[c] - pi[c] + be[c], 0.0f);
        }
    const float* mk = io.mask + r0;
    const float* bias_e = edge_b_.data_ptr<float>();
    const float* bias_n = node_b_.data_ptr<float>();
    for (int it = 0; it < c_.gnn_iterations; ++it) {
      // e' = relu(e W_e + n_i W_i + n_j W_j + b); e <- (1 - beta) e + beta e'.
      StageTimer t(1);
      linear(rows, n, g, edge_i_, ni, g);
      linear(rows, n, g, edge_j_, nj, g);
      linear(rows * a, e, g, edge_e_, pre, g);
      for (long s = 0; s < scenes; ++s)
        for (long i = 0; i < a; ++i)
          for (long j = 0; j < a; ++j) {
            const long k = ((s * a + i) * a + j) * g;
            const float* vi = ni + (s * a + i) * g;
            const float* vj = nj + (s * a + j) * g;
            for (long c = 0; c < g; ++c) {
              const float v = std::max(pre[k + c] + vi[c] + vj[c] + bias_e[c], 0.0f);
              e[k + c] = keep * e[k + c] + mix * v;
            }
          }
      // msg_ij = relu(e_ij W_e' + n_j W_n + b); n <- (1 - beta) n + beta mean_{valid j} msg_ij.
      t.next(2);
      linear(rows, n, g, node_n_, mj, g);
      linear(rows * a, e, g, node_e_, pre, g);
      for (long s = 0; s < scenes; ++s) {
        float count = 0;
        for (long j = 0; j < a; ++j) count += mk[s * a + j];
        count = std::max(count, 1.0f);
        for (long i = 0; i < a; ++i) {
          float* acc = n_next + (s * a + i) * g;
          std::fill(acc, acc + g, 0.0f);
          for (long j = 0; j < a; ++j) {
            const float w = mk[s * a + j];
            const long k = ((s * a + i) * a + j) * g;
            const float* vj = mj + (s * a + j) * g;
            for (long c = 0; c < g; ++c) acc[c] += std::max(pre[k + c] + vj[c] + bias_n[c], 0.0f) * w;
          }
          const float* nn = n + (s * a + i) * g;
          for (long c = 0; c < g; ++c) acc[c] = keep * nn[c] + mix * (acc[c] / count);
        }
      }
      std::swap(n, n_next);
    }
    linear(rows, n, g, dec_, out, c_.embed);
    for (long k = 0; k < rows * c_.embed; ++k) out[k] = std::max(out[k], 0.0f);
  }

  // IntentAttention before its output projection (folded into the GRU): qkv [rows, 3e] as the
  // model's view [q | k | v] x [heads, d]; out [rows, e], heads concatenated. logits is scratch
  // of scenes x a x a x heads: all heads of a pair (i, j) at once, so the loops run over the 64
  // contiguous channels (vectorisable) instead of 16 loops of 4.
  void intent_attention(const Io& io, long s0, long scenes, long a, const float* qkv, float* logits, float* out) const {
    const long heads = c_.intent_heads, e = c_.embed, d = e / heads;
    const float sqrt_d = static_cast<float>(std::sqrt(static_cast<double>(d)));
    const float* mk = io.mask + s0 * a;
    IMAPSIM_CHECK(e <= 256 && heads <= 64, "fast step: embed ", e, " heads ", heads);
    float prod[256];
    for (long s = 0; s < scenes; ++s)
      for (long i = 0; i < a; ++i) {
        const float* __restrict q = qkv + (s * a + i) * 3 * e;
        for (long j = 0; j < a; ++j) {
          const float* __restrict k = qkv + (s * a + j) * 3 * e + e;
          for (long c = 0; c < e; ++c) prod[c] = q[c] * k[c];
          float* __restrict w = logits + ((s * a + i) * a + j) * heads;
          const float bias = (1.0f - mk[s * a + j]) * -1e9f;
          for (long hh = 0; hh < heads; ++hh) {
            float dot = 0;
            for (long c = 0; c < d; ++c) dot += prod[hh * d + c];
            w[hh] = dot / sqrt_d + bias;
          }
        }
      }
    // Softmax over j (dim 2 of [scenes, i, j, heads]).
    const auto p = torch::softmax(torch::from_blob(logits, {scenes, a, a, heads}), 2);
    const float* pw = p.data_ptr<float>();
    for (long s = 0; s < scenes; ++s)
      for (long i = 0; i < a; ++i) {
        float* __restrict o = out + (s * a + i) * e;
        std::fill(o, o + e, 0.0f);
        for (long j = 0; j < a; ++j) {
          const float* __restrict w = pw + ((s * a + i) * a + j) * heads;
          const float* __restrict v = qkv + (s * a + j) * 3 * e + 2 * e;
          for (long hh = 0; hh < heads; ++hh)
            for (long c = 0; c < d; ++c) prod[hh * d + c] = w[hh];
          for (long c = 0; c < e; ++c) o[c] += prod[c] * v[c];
        }
      }
  }

  // MapAttention: per scene logits = q K^T / sqrt(e) + mask bias, softmax over polylines,
  // out = w V (zeros for a scene without map). logits is scratch of rows x polylines.
  void map_attention(const Io& io, long s0, long scenes, long a, const float* q, float* logits, float* out) const {
    const long e = c_.embed, l = io.polylines;
    const float sqrt_e = static_cast<float>(std::sqrt(static_cast<double>(e)));
    for (long s = 0; s < scenes; ++s) {
      const long sc = s0 + s;
      const float* mm = io.map_mask + sc * l;
      float* lg = logits + s * a * l;
      cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, static_cast<int>(a), static_cast<int>(l),
                  static_cast<int>(e), 1.0f, q + s * a * e, static_cast<int>(e), io.key + sc * l * e,
                  static_cast<int>(e), 0.0f, lg, static_cast<int>(l));
      for (long i = 0; i < a; ++i)
        for (long k = 0; k < l; ++k) lg[i * l + k] = lg[i * l + k] / sqrt_e + (1.0f - mm[k]) * -1e9f;
    }
    const auto p = torch::softmax(torch::from_blob(logits, {scenes * a, l}), -1);
    for (long s = 0; s < scenes; ++s) {
      const long sc = s0 + s;
      const float* mm = io.map_mask + sc * l;
      float any = 0;
      for (long k = 0; k < l; ++k) any += mm[k];
      float* o = out + s * a * e;
      if (!(any > 0)) {
        std::fill(o, o + a * e, 0.0f);
        continue;
      }
      cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, static_cast<int>(a), static_cast<int>(e),
                  static_cast<int>(l), 1.0f, p.data_ptr<float>() + s * a * l, static_cast<int>(l),
                  io.value + sc * l * e, static_cast<int>(e), 0.0f, o, static_cast<int>(e));
    }
  }

  ImapConfig c_;
  Variant variant_;
  Linear solo1_, solo2_, node_enc_, edge_i_, edge_j_, edge_e_, node_n_, node_e_, dec_, qkv_, map_q_;
  Linear ih_inter_, ih_intent_, ih_map_, hh_, head1_, head2_, head3_;
  torch::Tensor edge_enc_w_, edge_enc_b_, edge_b_, node_b_, b_ih_;
};

}  // namespace imapsim::imap::bench
