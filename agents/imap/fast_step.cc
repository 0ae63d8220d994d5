#include "agents/imap/fast_step.h"

// This translation unit is compiled with OpenMP (agents/imap/CMakeLists.txt): at::parallel_for
// is a header template that runs in parallel only where _OPENMP is defined (Debian's LibTorch
// uses the OpenMP backend); without it the step would run on one thread.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <ATen/Parallel.h>

#include "agents/imap/fast_math.h"
#include "agents/imap/fast_step_internal.h"
#include "learning/torch_unicycle.h"
#include "env/core/error.h"

namespace imapsim::imap {

using namespace fast;
// The state layout and feature widths the policy shares with training (learning/).
using learning::kActionDim;
using learning::kAgentAttrDim;

namespace {


}  // namespace


bool FastImapStep::weights_supported(const ImapNetImpl& net) {
  auto lin = [](const torch::nn::Linear& l) { return !l || (usable(l->weight) && usable(l->bias)); };
  for (const auto* l : {&net.solo1_, &net.solo2_, &net.node_enc_, &net.edge_enc_, &net.edge_net_, &net.node_net_,
                        &net.gnn_dec_, &net.intent_qkv_, &net.intent_out_, &net.map_q_, &net.head1_, &net.head2_,
                        &net.head3_, &net.edge_score_, &net.map_geo1_, &net.map_geo2_, &net.map_geo_value_})
    if (!lin(*l)) return false;
  if (net.intent_prior_.defined() && !usable(net.intent_prior_)) return false;
  const auto& g = net.gru_;
  if (!usable(g->weight_ih) || !usable(g->weight_hh) || !usable(g->bias_ih) || !usable(g->bias_hh)) return false;
  return net.head1_->weight.size(0) == kHeadWidth && net.head2_->weight.size(0) == kHeadWidth;
}

// Views of the module's parameters (valid while the module's parameters are not replaced: for
// the duration of one step).
FastImapStep::Weights FastImapStep::weights_of(const ImapNetImpl& net) {
  Weights w;
  w.c = net.config_;
  const long e = w.c.embed, gw = w.c.gnn_width;
  const auto& wih = net.gru_->weight_ih;  // [3H, 3e]: columns for inter | intent | map
  if (w.c.local) {
    // GRU input = W_ih (solo + [inter, intent, map]) + b = W_ih solo + b + the three blocks.
    w.solo1 = whole(net.solo1_), w.solo2 = whole(net.solo2_);
    w.ih_all = block(wih, 0, 3 * e, net.gru_->bias_ih);
    if (w.c.variant != Variant::kNoInteract) {
      w.node_enc = whole(net.node_enc_);
      w.edge_enc = whole(net.edge_enc_);  // [g, kEdgeFeatureDim]
      const auto& we = net.edge_net_->weight;
      w.edge_i = block(we, 0, gw), w.edge_j = block(we, gw, gw), w.edge_e = block(we, 2 * gw, gw);
      w.edge_b = net.edge_net_->bias.data_ptr<float>();
      const auto& wn = net.node_net_->weight;
      w.node_n = block(wn, 0, gw), w.node_e = block(wn, gw, gw);
      w.node_b = net.node_net_->bias.data_ptr<float>();
      w.dec = whole(net.gnn_dec_);
      w.qkv = whole(net.intent_qkv_);
      w.intent_out = whole(net.intent_out_);
      w.edge_score_w = net.edge_score_->weight.data_ptr<float>();
      w.edge_score_b = net.edge_score_->bias.data_ptr<float>();
      // softplus as torch's (threshold 20: linear above it), evaluated on every step so that no
      // stale copy of the parameter can outlive an optimizer step.
      const float* prior = net.intent_prior_.data_ptr<float>();
      for (long h = 0; h < w.c.intent_heads; ++h)
        w.intent_slope.push_back(prior[h] > 20.0f ? prior[h] : std::log1p(std::exp(prior[h])));
      w.ih_inter = block(wih, 0, e), w.ih_intent = block(wih, e, e), w.ih_map = block(wih, 2 * e, e);
    }
    if (w.c.variant == Variant::kMap) {
      w.map_q = whole(net.map_q_);
      w.map_geo1 = whole(net.map_geo1_), w.map_geo2 = whole(net.map_geo2_);
      w.map_geo_value = whole(net.map_geo_value_);
    }
  } else if (w.c.variant == Variant::kNoInteract) {
    w.solo1 = whole(net.solo1_), w.solo2 = whole(net.solo2_);
    w.ih_inter = block(wih, 0, 3 * e, net.gru_->bias_ih);
  } else {
    w.node_enc = whole(net.node_enc_);
    w.edge_enc_w = net.edge_enc_->weight.data_ptr<float>();  // [g, 2]
    w.edge_enc_b = net.edge_enc_->bias.data_ptr<float>();
    const auto& we = net.edge_net_->weight;  // [g, 3g]: columns for n_i, n_j, e_ij
    w.edge_i = block(we, 0, gw), w.edge_j = block(we, gw, gw), w.edge_e = block(we, 2 * gw, gw);
    w.edge_b = net.edge_net_->bias.data_ptr<float>();
    const auto& wn = net.node_net_->weight;  // [g, 2g]: columns for n_j, e_ij
    w.node_n = block(wn, 0, gw), w.node_e = block(wn, gw, gw);
    w.node_b = net.node_net_->bias.data_ptr<float>();
    w.dec = whole(net.gnn_dec_);
    w.qkv = whole(net.intent_qkv_);
    w.intent_out = whole(net.intent_out_);
    w.ih_inter = block(wih, 0, e, net.gru_->bias_ih);
    w.ih_intent = block(wih, e, e);
    w.ih_map = block(wih, 2 * e, e);
  }
  if (w.c.variant == Variant::kMap && !w.c.local) w.map_q = whole(net.map_q_);
  w.hh = block(net.gru_->weight_hh, 0, net.gru_->weight_hh.size(1), net.gru_->bias_hh);
  w.head1 = whole(net.head1_), w.head2 = whole(net.head2_), w.head3 = whole(net.head3_);
  return w;
}


// Scenes [s0, s1) of the batch, in blocks of kBlockScenes.
void FastImapStep::Weights::run_chunk(const Io& io, long s0, long s1, long a) const {
  for (long b0 = s0; b0 < s1; b0 += kBlockScenes) {
    const long b1 = std::min(s1, b0 + kBlockScenes);
    const long scenes = b1 - b0, rows = scenes * a, hd = c.hidden, e = c.embed, g = c.gnn_width;
    const long r0 = b0 * a;
    const long edges = rows * a;
    thread_local std::vector<float> scratch;
    const std::size_t need = static_cast<std::size_t>(
        rows * (kAgentFeatureDim + 8 * g + 8 * e + 9 * hd + 2 * kHeadWidth + c.intent_heads * a +
                std::max(io.polylines, 1L)) +
        2 * edges * g);
    if (scratch.size() < need) scratch.resize(need);
    float* next = scratch.data();
    auto take = [&](long n) {
      float* p = next;
      next += n;
      return p;
    };
    constexpr long kIn = kAgentFeatureDim;
    float* x = take(rows * kIn);
    float* gi = take(rows * 3 * hd);
    float* gh = take(rows * 3 * hd);

    // Node inputs as ImapNetImpl::agent_features: [x, y, cos, sin, v, length, width, type]
    // divided by the config's scales, zero for masked agents.
    const float scale[7] = {static_cast<float>(c.position_scale_m), static_cast<float>(c.position_scale_m), 1.0f,
                            1.0f, static_cast<float>(c.speed_scale_mps), static_cast<float>(c.size_scale_m),
                            static_cast<float>(c.size_scale_m)};
    for (long r = 0; r < rows; ++r) {
      const float m = io.mask[r0 + r];
      float* xr = x + r * kIn;
      for (long k = 0; k < 5; ++k) xr[k] = io.states[(r0 + r) * 5 + k] * m;
      for (long k = 0; k < kAgentAttrDim; ++k) xr[5 + k] = io.attr[(r0 + r) * kAgentAttrDim + k] * m;
      for (long k = 0; k < 7; ++k) xr[k] = xr[k] / scale[k];
      for (long k = 0; k < kIn; ++k) xr[k] = xr[k] * m;
    }
    if (c.local) {
      local_input(io, b0, scenes, a, x, gi);
    } else if (c.variant == Variant::kNoInteract) {
      float* t1 = take(rows * 3 * e);
      float* t2 = take(rows * 3 * e);
      linear(rows, x, kIn, solo1, t1, 3 * e);
      for (long k = 0; k < rows * 3 * e; ++k) t1[k] = std::max(t1[k], 0.0f);
      linear(rows, t1, 3 * e, solo2, t2, 3 * e);
      for (long k = 0; k < rows * 3 * e; ++k) t2[k] = std::max(t2[k], 0.0f);
      linear(rows, t2, 3 * e, ih_inter, gi, 3 * hd);
    } else {
      float* inter = take(rows * e);
      inter_gnn(io, b0, scenes, a, x, inter, take(rows * g * 8), take(edges * g), take(edges * g));
      StageTimer t(0);
      float* qkv_out = take(rows * 3 * e);
      float* att = take(rows * e);
      float* att_out = take(rows * e);
      float* att_logits = take(rows * c.intent_heads * a);
      linear(rows, io.hidden + r0 * hd, hd, qkv, qkv_out, 3 * e);
      t.next(3);
      intent_attention(io, b0, scenes, a, qkv_out, att_logits, att);
      t.next(5);
      linear(rows, att, e, intent_out, att_out, e);
      linear(rows, inter, e, ih_inter, gi, 3 * hd);
      linear(rows, att_out, e, ih_intent, gi, 3 * hd, true);
      if (io.key) {
        float* q = take(rows * e);
        float* mapped = take(rows * e);
        float* logits = take(rows * io.polylines);
        t.next(4);
        linear(rows, inter, e, map_q, q, e);
        map_attention(io, b0, scenes, a, q, logits, mapped);
        t.next(5);
        linear(rows, mapped, e, ih_map, gi, 3 * hd, true);
      }
    }
    // GRU cell in ATen's gru_cell order: r = s(gh_r + gi_r), z = s(gh_z + gi_z),
    // n = tanh(gi_n + gh_n r), h' = (h - n) z + n; masked agents keep h. The transcendentals
    // run once over the block (fast_math.h: vectorised; scalar std::exp / std::tanh were slower
    // than the whole step).
    const float* h = io.hidden + r0 * hd;
    float* h_out = io.hidden_out + r0 * hd;
    StageTimer t(6);
    linear(rows, h, hd, hh, gh, 3 * hd);
    {
      float* rz = take(rows * 2 * hd);
      float* n = take(rows * hd);
      for (long r = 0; r < rows; ++r)
        for (long k = 0; k < 2 * hd; ++k) rz[r * 2 * hd + k] = gh[r * 3 * hd + k] + gi[r * 3 * hd + k];
      sigmoid_inplace(rz, rows * 2 * hd);
      for (long r = 0; r < rows; ++r)
        for (long k = 0; k < hd; ++k)
          n[r * hd + k] = gi[r * 3 * hd + 2 * hd + k] + gh[r * 3 * hd + 2 * hd + k] * rz[r * 2 * hd + k];
      tanh_inplace(n, rows * hd);
      for (long r = 0; r < rows; ++r) {
        const bool live = io.mask[r0 + r] > 0.5f;
        const float* z = rz + r * 2 * hd + hd;
        for (long k = 0; k < hd; ++k) {
          const float nk = n[r * hd + k], hk = h[r * hd + k];
          const float step = (hk - nk) * z[k];
          h_out[r * hd + k] = live ? step + nk : hk;
        }
      }
    }
    t.next(7);
    float* y1 = take(rows * kHeadWidth);
    float* y2 = take(rows * kHeadWidth);
    linear(rows, h_out, hd, head1, y1, kHeadWidth);
    tanh_inplace(y1, rows * kHeadWidth);
    linear(rows, y1, kHeadWidth, head2, y2, kHeadWidth);
    tanh_inplace(y2, rows * kHeadWidth);
    linear(rows, y2, kHeadWidth, head3, io.mu + r0 * kActionDim, kActionDim);
  }
}

// e' = relu(e W_e + n_i W_i + n_j W_j + b); e <- (1 - beta) e + beta e', for the block's edges
// [scenes, a, a, g] (shared by both architectures' InterGNN).
// Built twice, as local_input (fast_step_local.cc). intent_attention is not: its AVX-512 clone
// was slower (0.45 -> 0.60 ms for 128 x 8), its per-head sums being 4 floats long.
__attribute__((target_clones("avx512f", "default"))) void FastImapStep::Weights::damped_edge_update(long scenes, long a, const float* n, float* e, float* ni, float* nj,
                                               float* pre) const {
  const long rows = scenes * a, g = c.gnn_width;
  const float keep = static_cast<float>(1.0 - c.damping), mix = static_cast<float>(c.damping);
  linear(rows, n, g, edge_i, ni, g);
  linear(rows, n, g, edge_j, nj, g);
  linear(rows * a, e, g, edge_e, pre, g);
  for (long s = 0; s < scenes; ++s)
    for (long i = 0; i < a; ++i)
      for (long j = 0; j < a; ++j) {
        const long k0 = ((s * a + i) * a + j) * g;
        const float* vi = ni + (s * a + i) * g;
        const float* vj = nj + (s * a + j) * g;
        for (long k = 0; k < g; ++k) {
          const float v = std::max(pre[k0 + k] + vi[k] + vj[k] + edge_b[k], 0.0f);
          e[k0 + k] = keep * e[k0 + k] + mix * v;
        }
      }
}

// InterGNN on the block's scenes; x [rows, 11] the scaled, masked node inputs (the edges read the
// masked positions from io.states), out [rows, embed].
void FastImapStep::Weights::inter_gnn(const Io& io, long s0, long scenes, long a, const float* x, float* out,
                                      float* nodes, float* e, float* pre) const {
  const long rows = scenes * a, g = c.gnn_width, r0 = s0 * a;
  const float keep = static_cast<float>(1.0 - c.damping), mix = static_cast<float>(c.damping);
  float* n = nodes;
  float* pw = nodes + rows * g;
  float* ni = nodes + 2 * rows * g;
  float* nj = nodes + 3 * rows * g;
  float* mj = nodes + 4 * rows * g;
  float* n_next = nodes + 5 * rows * g;
  linear(rows, x, kAgentFeatureDim, node_enc, n, g);
  for (long k = 0; k < rows * g; ++k) n[k] = std::max(n[k], 0.0f);
  // Edge encoder per node: e_ij = relu(W (p_j - p_i) / s + b) = relu(P_j - P_i + b),
  // P = (p / s) W^T, p the masked position.
  const float* we = edge_enc_w;
  const float* be = edge_enc_b;
  const float inv_s = static_cast<float>(1.0 / c.edge_scale_m);
  for (long r = 0; r < rows; ++r) {
    const float m = io.mask[r0 + r];
    const float px = io.states[(r0 + r) * 5] * m * inv_s, py = io.states[(r0 + r) * 5 + 1] * m * inv_s;
    for (long k = 0; k < g; ++k) pw[r * g + k] = px * we[k * 2] + py * we[k * 2 + 1];
  }
  for (long s = 0; s < scenes; ++s)
    for (long i = 0; i < a; ++i)
      for (long j = 0; j < a; ++j) {
        const float* pi = pw + (s * a + i) * g;
        const float* pj = pw + (s * a + j) * g;
        float* eij = e + ((s * a + i) * a + j) * g;
        for (long k = 0; k < g; ++k) eij[k] = std::max(pj[k] - pi[k] + be[k], 0.0f);
      }
  const float* mk = io.mask + r0;
  const float* bias_n = node_b;
  for (int it = 0; it < c.gnn_iterations; ++it) {
    // e' = relu(e W_e + n_i W_i + n_j W_j + b); e <- (1 - beta) e + beta e'.
    StageTimer t(1);
    damped_edge_update(scenes, a, n, e, ni, nj, pre);
    // msg_ij = relu(e_ij W_e' + n_j W_n + b); n <- (1 - beta) n + beta mean_{valid j} msg_ij.
    t.next(2);
    linear(rows, n, g, node_n, mj, g);
    linear(rows * a, e, g, node_e, pre, g);
    for (long s = 0; s < scenes; ++s) {
      float count = 0;
      for (long j = 0; j < a; ++j) count += mk[s * a + j];
      count = std::max(count, 1.0f);
      for (long i = 0; i < a; ++i) {
        float* acc = n_next + (s * a + i) * g;
        std::fill(acc, acc + g, 0.0f);
        for (long j = 0; j < a; ++j) {
          const float w = mk[s * a + j];
          const long k0 = ((s * a + i) * a + j) * g;
          const float* vj = mj + (s * a + j) * g;
          for (long k = 0; k < g; ++k) acc[k] += std::max(pre[k0 + k] + vj[k] + bias_n[k], 0.0f) * w;
        }
        const float* nn = n + (s * a + i) * g;
        for (long k = 0; k < g; ++k) acc[k] = keep * nn[k] + mix * (acc[k] / count);
      }
    }
    std::swap(n, n_next);
  }
  linear(rows, n, g, dec, out, c.embed);
  for (long k = 0; k < rows * c.embed; ++k) out[k] = std::max(out[k], 0.0f);
}

// IntentAttention before its output projection (folded into the GRU): qkv [rows, 3e] as the
// model's view [q | k | v] x [heads, d]; out [rows, e], heads concatenated. logits is scratch of
// scenes x a x a x heads: all heads of a pair (i, j) at once, so the loops run over the 64
// contiguous channels (vectorisable) instead of 16 loops of 4.
void FastImapStep::Weights::intent_attention(const Io& io, long s0, long scenes, long a, const float* qkv_in,
                                             float* logits, float* out, const float* distance) const {
  const long heads = c.intent_heads, e = c.embed, d = e / heads;
  const float sqrt_d = static_cast<float>(std::sqrt(static_cast<double>(d)));
  const float* mk = io.mask + s0 * a;
  const float prior_m = static_cast<float>(c.agent_prior_m);
  float prod[kMaxEmbed];
  for (long s = 0; s < scenes; ++s)
    for (long i = 0; i < a; ++i) {
      const float* __restrict q = qkv_in + (s * a + i) * 3 * e;
      for (long j = 0; j < a; ++j) {
        const float* __restrict k = qkv_in + (s * a + j) * 3 * e + e;
        for (long ch = 0; ch < e; ++ch) prod[ch] = q[ch] * k[ch];
        float* __restrict w = logits + ((s * a + i) * a + j) * heads;
        const float bias = (1.0f - mk[s * a + j]) * -1e9f;
        for (long hh = 0; hh < heads; ++hh) {
          float dot = 0;
          for (long ch = 0; ch < d; ++ch) dot += prod[hh * d + ch];
          w[hh] = dot / sqrt_d + bias;
        }
        if (distance) {
          const float scaled = distance[(s * a + i) * a + j] / prior_m;
          for (long hh = 0; hh < heads; ++hh) w[hh] = w[hh] - intent_slope[hh] * scaled;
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
        const float* __restrict v = qkv_in + (s * a + j) * 3 * e + 2 * e;
        for (long hh = 0; hh < heads; ++hh)
          for (long ch = 0; ch < d; ++ch) prod[hh * d + ch] = w[hh];
        for (long ch = 0; ch < e; ++ch) o[ch] += prod[ch] * v[ch];
      }
    }
}

// MapAttention: per scene logits = q K^T / sqrt(e) + mask bias, softmax over polylines,
// out = w V (zeros for a scene without map). logits is scratch of rows x polylines.
void FastImapStep::Weights::map_attention(const Io& io, long s0, long scenes, long a, const float* q, float* logits,
                                          float* out) const {
  const long e = c.embed, l = io.polylines;
  const float sqrt_e = static_cast<float>(std::sqrt(static_cast<double>(e)));
  for (long s = 0; s < scenes; ++s) {
    const long sc = s0 + s;
    const float* mm = io.map_mask + sc * l;
    float* lg = logits + s * a * l;
    gemm_nt(a, l, e, q + s * a * e, e, io.key + sc * l * e, e, 0.0f, lg, l);
    for (long i = 0; i < a; ++i)
      for (long k = 0; k < l; ++k) lg[i * l + k] = lg[i * l + k] / sqrt_e + (1.0f - mm[k]) * -1e9f;
  }
  const auto p = torch::softmax(torch::from_blob(logits, {scenes * a, l}), -1);
  for (long s = 0; s < scenes; ++s) {
    const long sc = s0 + s;
    weighted_map_values(p.data_ptr<float>() + s * a * l, io.value + sc * l * e, io.map_mask + sc * l, a, l, e,
                        out + s * a * e);
  }
}

namespace {
bool cpu_float(const torch::Tensor& t) {
  return t.defined() && t.device().is_cpu() && t.scalar_type() == torch::kFloat32 && t.layout() == torch::kStrided;
}
}  // namespace

bool FastImapStep::supports(const ImapNetImpl& net, const torch::Tensor& states, const torch::Tensor& attr,
                            const torch::Tensor& mask, const torch::Tensor& hidden, const MapEncoding& map) {
  const ImapConfig& c = net.config();
  // The attention diagnostics are recorded by the torch path only.
  if (c.local && net.stats_) return false;
  if (c.embed <= 0 || c.embed > kMaxEmbed || c.intent_heads <= 0 || c.embed % c.intent_heads != 0 ||
      c.hidden <= 0 || c.gnn_width <= 0 || c.gnn_iterations < 0)
    return false;
  if (!cpu_float(states) || !cpu_float(attr) || !cpu_float(mask) || !cpu_float(hidden)) return false;
  if (states.dim() != 3 || states.size(2) != 5) return false;
  const long b = states.size(0), a = states.size(1);
  if (b <= 0 || a <= 0) return false;
  if (attr.sizes() != torch::IntArrayRef{b, a, kAgentAttrDim} || mask.sizes() != torch::IntArrayRef{b, a} ||
      hidden.sizes() != torch::IntArrayRef{b, a, c.hidden})
    return false;
  if (c.local && c.variant == Variant::kMap && map.points.defined()) {
    if (!cpu_float(map.points) || !cpu_float(map.dirs) || !cpu_float(map.point_mask)) return false;
    if (!map.key.defined() || map.points.dim() != 4 || map.points.size(0) != b || map.points.size(3) != 2 ||
        map.dirs.sizes() != map.points.sizes() ||
        map.point_mask.sizes() != map.points.sizes().slice(0, 3) || map.key.size(1) != map.points.size(1))
      return false;
  }
  if (c.variant == Variant::kMap && map.embedding.defined()) {
    if (!cpu_float(map.key) || !cpu_float(map.value) || !cpu_float(map.mask)) return false;
    if (map.key.dim() != 3 || map.key.size(0) != b || map.key.size(2) != c.embed || map.key.size(1) <= 0) return false;
    if (map.value.sizes() != map.key.sizes() || map.mask.sizes() != torch::IntArrayRef{b, map.key.size(1)})
      return false;
  }
  return weights_supported(net);
}

struct FastImapStep::TransposedWeights::State {
  const ImapNetImpl* net = nullptr;
  Weights weights;
  std::vector<float> storage;  // every layer's W^T, one after the other
  State* enclosing = nullptr;  // the scope open when this one opened
};

namespace {
// The calling thread's innermost open scope, or null.
FastImapStep::TransposedWeights::State*& open_scope() {
  thread_local FastImapStep::TransposedWeights::State* scope = nullptr;
  return scope;
}
}  // namespace

FastImapStep::TransposedWeights::TransposedWeights(const ImapNetImpl& net) {
  if (!fast::avx512_kernels_enabled() || !weights_supported(net)) return;
  state_ = std::make_unique<State>();
  state_->net = &net;
  state_->weights = weights_of(net);
  std::size_t total = 0;
  state_->weights.for_each_linear([&](Linear& l) { total += static_cast<std::size_t>(l.n * l.k); });
  state_->storage.resize(total);
  float* next = state_->storage.data();
  state_->weights.for_each_linear([&](Linear& l) {
    fast::transpose(l.w, l.ld, l.n, l.k, next);
    l.wt = next;
    next += l.n * l.k;
  });
  state_->enclosing = open_scope();
  open_scope() = state_.get();
}

FastImapStep::TransposedWeights::~TransposedWeights() {
  if (state_) open_scope() = state_->enclosing;
}

std::optional<PolicyStep> FastImapStep::try_step(const ImapNetImpl& net, const torch::Tensor& states_in,
                                                 const torch::Tensor& attr_in, const torch::Tensor& mask_in,
                                                 const torch::Tensor& hidden_in, const MapEncoding& map) {
  if (!supports(net, states_in, attr_in, mask_in, hidden_in, map)) return std::nullopt;
  torch::NoGradGuard no_grad;
  // The innermost open scope for this network, else the weights read in place.
  const TransposedWeights::State* scope = open_scope();
  while (scope && scope->net != &net) scope = scope->enclosing;
  Weights in_place;
  if (!scope) in_place = weights_of(net);
  const Weights& w = scope ? scope->weights : in_place;
  const long b = states_in.size(0), a = states_in.size(1), hd = w.c.hidden;
  const auto states = states_in.contiguous(), attr = attr_in.contiguous(), mask = mask_in.contiguous();
  const auto hidden = hidden_in.contiguous();
  const bool use_map =
      w.c.variant == Variant::kMap && (w.c.local ? map.points.defined() : map.embedding.defined());
  torch::Tensor key, value, map_mask, points, dirs, point_mask;
  if (use_map) key = map.key.contiguous(), value = map.value.contiguous(), map_mask = map.mask.contiguous();
  if (use_map && w.c.local)
    points = map.points.contiguous(), dirs = map.dirs.contiguous(), point_mask = map.point_mask.contiguous();
  PolicyStep out;
  out.hidden = torch::empty({b, a, hd});
  out.mu = torch::empty({b, a, kActionDim});
  const Io io{states.data_ptr<float>(),
              attr.data_ptr<float>(),
              mask.data_ptr<float>(),
              hidden.data_ptr<float>(),
              use_map ? key.data_ptr<float>() : nullptr,
              use_map ? value.data_ptr<float>() : nullptr,
              use_map ? map_mask.data_ptr<float>() : nullptr,
              use_map ? key.size(1) : 0,
              out.hidden.data_ptr<float>(),
              out.mu.data_ptr<float>(),
              points.defined() ? points.data_ptr<float>() : nullptr,
              points.defined() ? dirs.data_ptr<float>() : nullptr,
              points.defined() ? point_mask.data_ptr<float>() : nullptr,
              points.defined() ? points.size(2) : 0};
  at::parallel_for(0, b, 1, [&](long s0, long s1) { w.run_chunk(io, s0, s1, a); });
  return out;
}

void set_fast_step_profile(FastStepProfile* profile) { fast::profile_target() = profile; }

}  // namespace imapsim::imap
