// The inference-only step of the local architecture (ImapNetImpl::local_input and what it calls,
// imap_model.cc), in the style of fast_step.cc: one GEMM per linear layer on a block's rows,
// fused loops for the per-pair and per-segment terms, softmaxes in place. The maths follows the
// torch path term by term and in the same order of additions, so the two agree to ~1e-6
// (tests/agents/imap/fast_step_test.cc holds them to 1e-5).
#include <cmath>
#include <limits>
#include <vector>

#include "agents/imap/fast_math.h"
#include "agents/imap/fast_step_internal.h"
#include "learning/torch_unicycle.h"

namespace imapsim::imap {

using namespace fast;
// The state layout and feature widths the policy shares with training (learning/).
using learning::kCos;
using learning::kSin;
using learning::kSpeed;
using learning::kX;
using learning::kY;

namespace {

constexpr float kMaskedLogit = -1e9f;  // as imap_model.cc: exp underflows to exactly 0

// Softmax of v[0..n) in place (max-subtracted, as torch's).
void softmax_inplace(float* v, long n) {
  float top = -std::numeric_limits<float>::infinity();
  for (long k = 0; k < n; ++k) top = std::max(top, v[k]);
  float sum = 0.0f;
  for (long k = 0; k < n; ++k) sum += v[k] = std::exp(v[k] - top);
  for (long k = 0; k < n; ++k) v[k] /= sum;
}

}  // namespace

// Built twice (target_clones, chosen once at load time): an AVX-512 clone, in which the per-pair
// and per-segment loops below vectorise 16 wide (the 128 x 8 step 5.9 -> 5.5 ms on the 2-core
// AVX-512 VM), and the portable one for every other CPU.
__attribute__((target_clones("avx512f", "default"))) void FastImapStep::Weights::local_input(const Io& io, long s0, long scenes, long a, const float* x,
                                        float* gi) const {
  const long rows = scenes * a, pairs = rows * a, e = c.embed, g = c.gnn_width, hd = c.hidden, r0 = s0 * a;
  const long l = io.points ? io.polylines : 0, p = io.points_per_segment;
  constexpr long kIn = kAgentFeatureDim, kGeo = kMapGeometryDim, kEdge = kEdgeFeatureDim;
  thread_local std::vector<float> storage;
  // Every take() below, counted by shape.
  Scratch scratch(storage, static_cast<std::size_t>(rows * (14 * e + 5 * g + 6 + kGeo) +
                                                    pairs * (kEdge + 3 + 2 * g + c.intent_heads) +
                                                    rows * l * (kGeo + 2) + a * l * 2 + 2 * l * p + 2 * l + scenes));

  StageTimer timer(8);
  // Skip path: No Interact.'s encoder, through the whole GRU input block (with its bias).
  float* t1 = scratch.take(rows * 3 * e);
  float* t2 = scratch.take(rows * 3 * e);
  linear(rows, x, kIn, solo1, t1, 3 * e);
  relu_inplace(t1, rows * 3 * e);
  linear(rows, t1, 3 * e, solo2, t2, 3 * e);
  relu_inplace(t2, rows * 3 * e);
  linear(rows, t2, 3 * e, ih_all, gi, 3 * hd);
  if (c.variant == Variant::kNoInteract) return;

  timer.next(9);
  // Masked states, as torch_step's s = states * mask.
  float* s = scratch.take(rows * 5);
  for (long r = 0; r < rows; ++r)
    for (long k = 0; k < 5; ++k) s[r * 5 + k] = io.states[(r0 + r) * 5 + k] * io.mask[r0 + r];

  // Pair geometry (ImapNetImpl::pair_geometry): receiver-frame features of j seen from i.
  float* feat = scratch.take(pairs * kEdge);
  float* dist = scratch.take(pairs);
  float* bias = scratch.take(pairs);
  float* any = scratch.take(rows);
  const float prior_m = static_cast<float>(c.agent_prior_m);
  for (long sc = 0; sc < scenes; ++sc)
    for (long i = 0; i < a; ++i) {
      const float* si = s + (sc * a + i) * 5;
      const float mi = io.mask[r0 + sc * a + i];
      float neighbours = 0.0f;
      for (long j = 0; j < a; ++j) {
        const float* sj = s + (sc * a + j) * 5;
        const long q = (sc * a + i) * a + j;
        const float dx = sj[kX] - si[kX], dy = sj[kY] - si[kY];
        const float ci = si[kCos], sni = si[kSin], cj = sj[kCos], snj = sj[kSin];
        const float lx = ci * dx + sni * dy, ly = ci * dy - sni * dx;
        const float d = std::sqrt(dx * dx + dy * dy + 1e-4f);
        const float crel = ci * cj + sni * snj, srel = ci * snj - sni * cj;
        const float rvx = sj[kSpeed] * crel - si[kSpeed], rvy = sj[kSpeed] * srel;
        const float gd = 1.0f / (1.0f + d / 20.0f);
        const float ahead = std::exp(-ly * ly / 4.0f) * std::exp(-lx / 20.0f) * (lx > 0 ? 1.0f : 0.0f);
        float* f = feat + q * kEdge;
        f[0] = lx * gd / 10.0f, f[1] = ly * gd / 10.0f, f[2] = rvx / 10.0f, f[3] = rvy / 10.0f;
        f[4] = crel, f[5] = srel, f[6] = std::exp(-d / 10.0f), f[7] = ahead;
        dist[q] = d;
        const float nb = i == j ? 0.0f : mi * io.mask[r0 + sc * a + j];
        neighbours += nb;
        bias[q] = (1.0f - nb) * kMaskedLogit - d / prior_m;
      }
      any[sc * a + i] = neighbours > 0 ? 1.0f : 0.0f;
    }

  timer.next(10);
  // InterGNN with the attention-weighted mean over neighbours (ImapNetImpl::local_inter_gnn).
  const float keep = static_cast<float>(1.0 - c.damping), mix = static_cast<float>(c.damping);
  float* n = scratch.take(rows * g);
  float* n_next = scratch.take(rows * g);
  float* ni = scratch.take(rows * g);
  float* nj = scratch.take(rows * g);
  float* mj = scratch.take(rows * g);
  float* edges = scratch.take(pairs * g);
  float* pre = scratch.take(pairs * g);
  float* w = scratch.take(pairs);
  linear(rows, x, kIn, node_enc, n, g);
  relu_inplace(n, rows * g);
  linear(pairs, feat, kEdge, edge_enc, edges, g);
  relu_inplace(edges, pairs * g);
  for (int it = 0; it < c.gnn_iterations; ++it) {
    damped_edge_update(scenes, a, n, edges, ni, nj, pre);
    // w_ij = softmax_j(score(e_ij) + bias_ij), zero for an agent without neighbours.
    for (long q = 0; q < pairs; ++q) {
      float score = edge_score_b[0];
      const float* eq = edges + q * g;
      for (long k = 0; k < g; ++k) score += eq[k] * edge_score_w[k];
      w[q] = score + bias[q];
    }
    for (long r = 0; r < rows; ++r) {
      softmax_inplace(w + r * a, a);
      for (long j = 0; j < a; ++j) w[r * a + j] *= any[r];
    }
    linear(rows, n, g, node_n, mj, g);
    linear(pairs, edges, g, node_e, pre, g);
    for (long sc = 0; sc < scenes; ++sc)
      for (long i = 0; i < a; ++i) {
        const long r = sc * a + i;
        float* acc = n_next + r * g;
        std::fill(acc, acc + g, 0.0f);
        for (long j = 0; j < a; ++j) {
          const float wij = w[r * a + j];
          const long k0 = (r * a + j) * g;
          const float* vj = mj + (sc * a + j) * g;
          for (long k = 0; k < g; ++k) acc[k] += wij * std::max(pre[k0 + k] + vj[k] + node_b[k], 0.0f);
        }
        const float* nn = n + r * g;
        for (long k = 0; k < g; ++k) acc[k] = keep * nn[k] + mix * acc[k];
      }
    std::swap(n, n_next);
  }
  float* inter = scratch.take(rows * e);
  linear(rows, n, g, dec, inter, e);
  relu_inplace(inter, rows * e);
  linear(rows, inter, e, ih_inter, gi, 3 * hd, true);

  timer.next(11);
  // IntentAttention with the per-head distance prior, through its output projection.
  float* qkv_out = scratch.take(rows * 3 * e);
  float* att = scratch.take(rows * e);
  float* att_out = scratch.take(rows * e);
  float* att_logits = scratch.take(pairs * c.intent_heads);
  linear(rows, io.hidden + r0 * hd, hd, qkv, qkv_out, 3 * e);
  intent_attention(io, s0, scenes, a, qkv_out, att_logits, att, dist);
  linear(rows, att, e, intent_out, att_out, e);
  linear(rows, att_out, e, ih_intent, gi, 3 * hd, true);
  if (!l) return;

  // MapAttention over agent-relative geometry (ImapNetImpl::local_map_attention). Laid out as
  // structure of arrays over the (agent, segment) pairs of the block's scenes, so that the loops
  // below vectorise: squared distances to every point (invalid points infinitely far), the argmin
  // per segment (point 0 when none is valid, as in the torch path), the geometry in the agent's
  // frame; then the transcendentals (fast_math.h), once for the whole block (per
  // scene, the three calls' dispatch cost more than their 512 elements); then per scene the
  // geometry MLP unrolled over its 16 hidden units and the logits; one softmax for the block;
  // then per scene the weighted values.
  float* q = scratch.take(rows * e);
  float* mapped = scratch.take(rows * e);
  float* px = scratch.take(l * p);
  float* py = scratch.take(l * p);
  float* __restrict best_d = scratch.take(l);
  float* __restrict best = scratch.take(l);
  const long pairs_m = a * l;  // per scene
  float* geo_all[kGeo];
  for (auto& col : geo_all) col = scratch.take(scenes * pairs_m);
  float* seg_dist_all = scratch.take(scenes * pairs_m);
  float* score = scratch.take(pairs_m);
  float* lg_t = scratch.take(pairs_m);
  float* lg_all = scratch.take(rows * l);
  float* gsum = scratch.take(rows * kGeo);
  float* has_map = scratch.take(scenes);  // 1 for a scene with a valid segment
  linear(rows, inter, e, map_q, q, e);
  const float sqrt_e = static_cast<float>(std::sqrt(static_cast<double>(e)));
  const float map_prior_m = static_cast<float>(c.map_prior_m);
  const float inf = std::numeric_limits<float>::infinity();
  const long hidden_geo = map_geo1.n;
  timer.next(12);
  for (long sc = 0; sc < scenes; ++sc) {
    const long b = s0 + sc;
    const float* pts = io.points + b * l * p * 2;
    const float* dirs = io.dirs + b * l * p * 2;
    const float* pmask = io.point_mask + b * l * p;
    float* geo[kGeo];
    for (long f = 0; f < kGeo; ++f) geo[f] = geo_all[f] + sc * pairs_m;
    float* seg_dist = seg_dist_all + sc * pairs_m;
    // Points transposed to [P, L]: the argmin then runs over 8 or 16 segments at once.
    for (long li = 0; li < l; ++li)
      for (long k = 0; k < p; ++k) {
        const long src = li * p + k;
        const bool valid = pmask[src] >= 0.5f;
        px[k * l + li] = valid ? pts[2 * src] : inf, py[k * l + li] = valid ? pts[2 * src + 1] : inf;
      }
    for (long i = 0; i < a; ++i) {
      const float* si = s + (sc * a + i) * 5;
      const float ax = si[kX], ay = si[kY], co = si[kCos], sn = si[kSin];
      std::fill(best_d, best_d + l, inf);
      std::fill(best, best + l, 0.0f);
      for (long k = 0; k < p; ++k) {
        const float* __restrict xk = px + k * l;
        const float* __restrict yk = py + k * l;
        // Arithmetic rather than a select on a float index, which GCC vectorises.
        const float kk = static_cast<float>(k);
        for (long li = 0; li < l; ++li) {
          const float dx = xk[li] - ax, dy = yk[li] - ay;
          const float dd = dx * dx + dy * dy;
          const float closer = static_cast<float>(dd < best_d[li]);
          best[li] += closer * (kk - best[li]);
          best_d[li] = std::min(dd, best_d[li]);
        }
      }
      for (long li = 0; li < l; ++li) {
        const long pt = li * p + static_cast<long>(best[li]);
        const float dx = pts[2 * pt] - ax, dy = pts[2 * pt + 1] - ay;
        const float* u = dirs + 2 * pt;
        const long m = i * l + li;
        const float d = std::sqrt(dx * dx + dy * dy + 1e-4f);
        geo[0][m] = (co * dx + sn * dy) / 20.0f, geo[1][m] = (co * dy - sn * dx) / 5.0f;
        geo[2][m] = co * u[0] + sn * u[1], geo[3][m] = co * u[1] - sn * u[0], geo[4][m] = -d / 5.0f;
        seg_dist[m] = d;
      }
    }
  }
  timer.next(13);
  tanh_inplace(geo_all[0], scenes * pairs_m);
  tanh_inplace(geo_all[1], scenes * pairs_m);
  exp_inplace(geo_all[4], scenes * pairs_m);
  // Logits of every (agent, segment) pair of the block, then one softmax over the segments of
  // all the block's rows (ATen's vectorised kernel), then the weighted values per scene.
  for (long sc = 0; sc < scenes; ++sc) {
    const long b = s0 + sc;
    const float* mm = io.map_mask + b * l;
    const float* geo[kGeo];
    for (long f = 0; f < kGeo; ++f) geo[f] = geo_all[f] + sc * pairs_m;
    const float* seg_dist = seg_dist_all + sc * pairs_m;
    // score = map_geo2(relu(map_geo1(geo))).
    std::fill(score, score + pairs_m, map_geo2.bias[0]);
    for (long k = 0; k < hidden_geo; ++k) {
      const float* w1 = map_geo1.w + k * map_geo1.ld;
      const float b1 = map_geo1.bias[k], w2 = map_geo2.w[k];
      for (long m = 0; m < pairs_m; ++m) {
        float v = b1;
        for (long f = 0; f < kGeo; ++f) v += w1[f] * geo[f][m];
        score[m] += w2 * std::max(v, 0.0f);
      }
    }
    // q K^T computed as (K q^T)^T: the product then reads the scene's keys [l, e] as they are
    // and transposes only q's a x e block (gemm_nt repacks its right-hand matrix).
    gemm_nt(l, a, e, io.key + b * l * e, e, q + sc * a * e, e, 0.0f, lg_t, a);
    float* lg = lg_all + sc * pairs_m;
    for (long i = 0; i < a; ++i)
      for (long li = 0; li < l; ++li) {
        const long m = i * l + li;
        lg[m] = lg_t[li * a + i] / sqrt_e + score[m] - seg_dist[m] / map_prior_m + (1.0f - mm[li]) * kMaskedLogit;
      }
  }
  const auto weights = torch::softmax(torch::from_blob(lg_all, {rows, l}), -1);
  const float* w_all = weights.data_ptr<float>();
  // out = w V + map_geo_value(sum_l w_l geo_l) + bias, zero for a scene without a valid segment.
  for (long sc = 0; sc < scenes; ++sc) {
    const long b = s0 + sc;
    const float* lg = w_all + sc * pairs_m;
    has_map[sc] = weighted_map_values(lg, io.value + b * l * e, io.map_mask + b * l, a, l, e, mapped + sc * a * e);
    for (long i = 0; i < a; ++i)
      for (long f = 0; f < kGeo; ++f) {
        const float* gf = geo_all[f] + sc * pairs_m + i * l;
        float sum = 0.0f;
        for (long li = 0; li < l; ++li) sum += lg[i * l + li] * gf[li];
        gsum[(sc * a + i) * kGeo + f] = sum;
      }
  }
  linear(rows, gsum, kGeo, map_geo_value, mapped, e, /*accumulate=*/true);
  for (long sc = 0; sc < scenes; ++sc) {
    float* out = mapped + sc * a * e;
    if (has_map[sc] == 0.0f) {
      std::fill(out, out + a * e, 0.0f);
      continue;
    }
    for (long i = 0; i < a; ++i)
      for (long k = 0; k < e; ++k) out[i * e + k] += map_geo_value.bias[k];
  }
  linear(rows, mapped, e, ih_map, gi, 3 * hd, true);
}

}  // namespace imapsim::imap
