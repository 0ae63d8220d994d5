#include "agents/imap/imap_model.h"

#include <cmath>
#include <limits>

#include "agents/imap/fast_step.h"
#include "learning/torch_unicycle.h"
#include "env/core/error.h"

namespace imapsim::imap {

// The state layout and feature widths the policy shares with training (learning/).
using learning::kActionDim;
using learning::kCos;
using learning::kMapPointDim;
using learning::kSin;
using learning::kSpeed;
using learning::kStateDim;
using learning::kX;
using learning::kY;

namespace F = torch::nn::functional;

namespace {
// Added to attention logits of masked keys. A finite value (not -inf) keeps a row whose keys are
// all masked finite; exp(-1e9) is exactly 0 in float, so masked keys get exactly zero weight.
constexpr double kMaskedLogit = -1e9;

torch::Tensor logit_bias(const torch::Tensor& key_mask) { return (1.0 - key_mask) * kMaskedLogit; }
}  // namespace

std::string_view to_string(Variant v) {
  switch (v) {
    case Variant::kNoInteract: return "no_interact";
    case Variant::kInteract: return "interact";
    case Variant::kMap: return "map";
  }
  return "?";
}

std::optional<Variant> parse_variant(std::string_view name, bool* nlls) {
  if (nlls) *nlls = false;
  if (name == "no_interact") return Variant::kNoInteract;
  if (name == "interact") return Variant::kInteract;
  if (name == "map") return Variant::kMap;
  if (name == "map_nlls") {
    if (nlls) *nlls = true;
    return Variant::kMap;
  }
  return std::nullopt;
}

ImapNetImpl::ImapNetImpl(const ImapConfig& c) : config_(c) {
  IMAPSIM_CHECK(c.embed % c.intent_heads == 0, "embed ", c.embed, " not divisible by heads ", c.intent_heads);
  const int g = c.gnn_width, e = c.embed;
  // The local architecture keeps No Interact.'s encoder in every variant as the skip path.
  if (c.variant == Variant::kNoInteract || c.local) {
    solo1_ = register_module("solo1", torch::nn::Linear(kAgentFeatureDim, 3 * e));
    solo2_ = register_module("solo2", torch::nn::Linear(3 * e, 3 * e));
  }
  if (c.variant != Variant::kNoInteract) {
    node_enc_ = register_module("node_enc", torch::nn::Linear(kAgentFeatureDim, g));
    edge_enc_ = register_module("edge_enc", torch::nn::Linear(c.local ? kEdgeFeatureDim : 2, g));
    edge_net_ = register_module("edge_net", torch::nn::Linear(3 * g, g));  // N_e: 96 -> 32
    node_net_ = register_module("node_net", torch::nn::Linear(2 * g, g));  // N_n: 64 -> 32
    gnn_dec_ = register_module("gnn_dec", torch::nn::Linear(g, e));
    intent_qkv_ = register_module("intent_qkv", torch::nn::Linear(c.hidden, 3 * e));
    intent_out_ = register_module("intent_out", torch::nn::Linear(e, e));
    if (c.local) {
      edge_score_ = register_module("edge_score", torch::nn::Linear(g, 1));
      // Slopes from 0.05 to 1.3 per agent_prior_m at init: some heads local, some scene-wide.
      intent_prior_ = register_parameter("intent_prior", torch::linspace(-3.0, 1.0, c.intent_heads));
    }
  }
  if (c.variant == Variant::kMap) {
    const int s = e / 2;  // VectorNet subgraph: each layer outputs [node (s), max-pool (s)]
    sub1_ = register_module("sub1", torch::nn::Linear(kMapPointDim, s));
    sub2_ = register_module("sub2", torch::nn::Linear(e, s));
    sub3_ = register_module("sub3", torch::nn::Linear(e, s));
    sub_ln1_ = register_module("sub_ln1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({s})));
    sub_ln2_ = register_module("sub_ln2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({s})));
    sub_ln3_ = register_module("sub_ln3", torch::nn::LayerNorm(torch::nn::LayerNormOptions({s})));
    global_qkv_ = register_module("global_qkv", torch::nn::Linear(e, 3 * e));
    map_q_ = register_module("map_q", torch::nn::Linear(e, e));
    map_k_ = register_module("map_k", torch::nn::Linear(e, e));
    map_v_ = register_module("map_v", torch::nn::Linear(e, e));
    if (c.local) {
      map_geo1_ = register_module("map_geo1", torch::nn::Linear(kMapGeometryDim, 16));
      map_geo2_ = register_module("map_geo2", torch::nn::Linear(16, 1));
      map_geo_value_ = register_module("map_geo_value", torch::nn::Linear(kMapGeometryDim, e));
    }
  }
  gru_ = register_module("gru", torch::nn::GRUCell(3 * e, c.hidden));
  head1_ = register_module("head1", torch::nn::Linear(c.hidden, 64));
  head2_ = register_module("head2", torch::nn::Linear(64, 64));
  head3_ = register_module("head3", torch::nn::Linear(64, kActionDim));
  log_std_ = register_parameter("log_std", torch::full({kActionDim}, c.init_log_std));
  bounds_ = register_buffer(
      "bounds", torch::tensor({c.dynamics.max_accel_mps2, c.dynamics.max_yaw_rate_radps}, torch::kFloat32));
}

torch::Tensor ImapNetImpl::zero_hidden(long batch, long agents) const {
  return torch::zeros({batch, agents, config_.hidden});
}

torch::Tensor ImapNetImpl::agent_features(const torch::Tensor& s, const torch::Tensor& attr) const {
  const auto& c = config_;
  auto pos = s.narrow(-1, 0, 2) / c.position_scale_m;
  auto head = s.narrow(-1, 2, 2);
  auto speed = s.narrow(-1, 4, 1) / c.speed_scale_mps;
  auto size = attr.narrow(-1, 0, 2) / c.size_scale_m;
  auto type = attr.narrow(-1, 2, kNumAgentTypes);
  return torch::cat({pos, head, speed, size, type}, -1);
}

// e'_ij = N_e([n_i, n_j, e_ij]) mixed into e with the damping (one InterGNN iteration's edges).
torch::Tensor ImapNetImpl::damped_edge_update(const torch::Tensor& n, const torch::Tensor& e) {
  const int g = config_.gnn_width;
  const double beta = config_.damping;
  const auto& we = edge_net_->weight;  // [g, 3g]: columns for n_i, n_j, e_ij
  auto ni = torch::matmul(n, we.narrow(1, 0, g).t());
  auto nj = torch::matmul(n, we.narrow(1, g, g).t());
  auto e_new = torch::relu(torch::matmul(e, we.narrow(1, 2 * g, g).t()) + ni.unsqueeze(2) + nj.unsqueeze(1) +
                           edge_net_->bias);
  return (1.0 - beta) * e + beta * e_new;
}

// The messages N_n([n_j, e_ij]) of every edge, [B, i, j, g].
torch::Tensor ImapNetImpl::node_messages(const torch::Tensor& n, const torch::Tensor& e) {
  const int g = config_.gnn_width;
  const auto& wn = node_net_->weight;  // [g, 2g]: columns for n_j, e_ij
  auto mj = torch::matmul(n, wn.narrow(1, 0, g).t()).unsqueeze(1);  // [B, 1, j, g]
  return torch::relu(torch::matmul(e, wn.narrow(1, g, g).t()) + mj + node_net_->bias);
}

// InterGNN. Linear layers on concatenations [a, b, c] are applied as W_a a + W_b b + W_c c
// (identical maths) so that the per-node parts are computed once per node, not per edge: the
// edge tensors [B, A, A, 32] dominate the cost of the whole policy step.
torch::Tensor ImapNetImpl::inter_gnn(const torch::Tensor& s, const torch::Tensor& feats,
                                     const torch::Tensor& mask) {
  const auto& c = config_;
  const double beta = c.damping;
  auto n = torch::relu(node_enc_(feats));                               // [B, A, g]
  auto pos = s.narrow(-1, 0, 2);
  auto rel = (pos.unsqueeze(1) - pos.unsqueeze(2)) / c.edge_scale_m;   // [B, i, j, 2] = p_j - p_i
  auto e = torch::relu(edge_enc_(rel));                                 // [B, A, A, g]
  auto wmask = mask.unsqueeze(1).unsqueeze(-1);                         // [B, 1, j, 1]
  auto count = mask.sum(-1).clamp_min(1.0).view({-1, 1, 1});           // [B, 1, 1]
  for (int it = 0; it < c.gnn_iterations; ++it) {
    e = damped_edge_update(n, e);
    auto msg = node_messages(n, e);
    auto n_new = (msg * wmask).sum(2) / count;                           // mean over valid j
    n = (1.0 - beta) * n + beta * n_new;
  }
  return torch::relu(gnn_dec_(n));                                      // [B, A, embed]
}

// Hand-written rather than torch::nn::MultiheadAttention: it keeps the [B, A, ...] layout
// (the 1.13 C++ module is sequence-first) and the exact key-mask semantics we test.
torch::Tensor ImapNetImpl::intent_attention(const torch::Tensor& h, const torch::Tensor& mask,
                                            const torch::Tensor& distance) {
  const auto& c = config_;
  const long b = h.size(0), a = h.size(1), heads = c.intent_heads, d = c.embed / c.intent_heads;
  auto qkv = intent_qkv_(h).view({b, a, 3, heads, d}).permute({2, 0, 3, 1, 4});  // [3, B, H, A, d]
  auto q = qkv[0], k = qkv[1], v = qkv[2];
  auto logits = torch::matmul(q, k.transpose(-1, -2)) / std::sqrt(static_cast<double>(d));
  logits = logits + logit_bias(mask).view({b, 1, 1, a});
  if (distance.defined())
    logits = logits - F::softplus(intent_prior_).view({1, heads, 1, 1}) * (distance / c.agent_prior_m).unsqueeze(1);
  auto w = torch::softmax(logits, -1);
  auto out = torch::matmul(w, v).permute({0, 2, 1, 3}).reshape({b, a, c.embed});
  return intent_out_(out);
}

MapEncoding ImapNetImpl::encode_map(const torch::Tensor& points, const torch::Tensor& point_mask) {
  MapEncoding enc;
  if (config_.variant != Variant::kMap) return enc;
  IMAPSIM_CHECK(points.dim() == 4 && points.size(-1) == kMapPointDim, "map points shape ", points.sizes());
  const auto& c = config_;
  auto pm = point_mask.unsqueeze(-1);  // [B, L, P, 1]
  auto xy = points.narrow(-1, 0, 2) / c.position_scale_m;
  auto x = torch::cat({xy, points.narrow(-1, 2, kMapPointDim - 2)}, -1) * pm;
  // After ReLU every value is >= 0, so zeroing padded points before the max-pool leaves the
  // pool unchanged: padded points change nothing (and an empty polyline pools to 0).
  auto layer = [&](torch::nn::Linear& lin, torch::nn::LayerNorm& ln, const torch::Tensor& in) {
    auto y = torch::relu(ln(lin(in))) * pm;
    auto pool = std::get<0>(y.max(2, true)).expand_as(y);
    return torch::cat({y, pool}, -1) * pm;
  };
  x = layer(sub1_, sub_ln1_, x);
  x = layer(sub2_, sub_ln2_, x);
  x = layer(sub3_, sub_ln3_, x);
  auto poly = std::get<0>(x.max(2));                                   // [B, L, embed]
  auto poly_mask = (point_mask.sum(-1) > 0).to(points.scalar_type());  // [B, L]
  // VectorNet global interaction graph: one self-attention layer over the polylines (with a
  // residual connection, which trains faster here).
  auto qkv = global_qkv_(poly).chunk(3, -1);
  auto logits = torch::matmul(qkv[0], qkv[1].transpose(-1, -2)) / std::sqrt(static_cast<double>(c.embed));
  logits = logits + logit_bias(poly_mask).unsqueeze(1);
  auto glob = poly + torch::matmul(torch::softmax(logits, -1), qkv[2]);
  enc.embedding = glob * poly_mask.unsqueeze(-1);
  enc.mask = poly_mask;
  enc.key = map_k_(enc.embedding);
  enc.value = map_v_(enc.embedding);
  if (c.local) {
    enc.points = points.narrow(-1, 0, 2).contiguous();
    enc.dirs = points.narrow(-1, 2, 2).contiguous();
    enc.points_xy = enc.points.to(torch::kFloat32).contiguous();
    enc.point_mask = point_mask;
  }
  return enc;
}

ImapNetImpl::PairGeometry ImapNetImpl::pair_geometry(const torch::Tensor& s, const torch::Tensor& mask) const {
  auto x = s.select(-1, kX), y = s.select(-1, kY), co = s.select(-1, kCos), si = s.select(-1, kSin);
  auto v = s.select(-1, kSpeed);
  auto dx = x.unsqueeze(1) - x.unsqueeze(2), dy = y.unsqueeze(1) - y.unsqueeze(2);  // [B, i, j]
  auto ci = co.unsqueeze(2), sni = si.unsqueeze(2), cj = co.unsqueeze(1), snj = si.unsqueeze(1);
  auto lx = ci * dx + sni * dy, ly = ci * dy - sni * dx;
  // The epsilon keeps the gradient of the distance finite on the diagonal (i = j, d = 0).
  auto d = (dx * dx + dy * dy + 1e-4).sqrt();
  auto crel = ci * cj + sni * snj, srel = ci * snj - sni * cj;
  auto rvx = v.unsqueeze(1) * crel - v.unsqueeze(2), rvy = v.unsqueeze(1) * srel;
  auto g = 1.0 / (1.0 + d / 20.0);
  auto ahead = torch::exp(-ly * ly / 4.0) * torch::exp(-lx / 20.0) * (lx > 0).to(s.scalar_type());
  PairGeometry geo;
  geo.features = torch::stack({lx * g / 10.0, ly * g / 10.0, rvx / 10.0, rvy / 10.0, crel, srel,
                               torch::exp(-d / 10.0), ahead}, -1);
  geo.distance = d;
  const long a = s.size(1);
  auto off_diagonal = 1.0 - torch::eye(a, s.options());
  geo.neighbour = mask.unsqueeze(2) * mask.unsqueeze(1) * off_diagonal;
  return geo;
}

// As inter_gnn (per-node parts of the concatenated linear layers computed once per node), with
// receiver-frame edges and an attention-weighted mean over the neighbours whose logits are a
// learnt edge score minus distance / agent_prior_m: near agents speak loudest from the start.
torch::Tensor ImapNetImpl::local_inter_gnn(const torch::Tensor& feats, const PairGeometry& geo) {
  const auto& c = config_;
  const double beta = c.damping;
  auto n = torch::relu(node_enc_(feats));                // [B, A, g]
  auto e = torch::relu(edge_enc_(geo.features));         // [B, A, A, g]
  auto bias = logit_bias(geo.neighbour) - geo.distance / c.agent_prior_m;
  auto any = (geo.neighbour.sum(-1, true) > 0).to(feats.scalar_type());  // [B, A, 1]
  for (int it = 0; it < c.gnn_iterations; ++it) {
    e = damped_edge_update(n, e);
    auto w = torch::softmax(edge_score_(e).squeeze(-1) + bias, -1) * any;  // [B, i, j]
    auto msg = node_messages(n, e);
    auto n_new = torch::matmul(w.unsqueeze(2), msg).squeeze(2);              // sum_j w_ij msg_ij
    n = (1.0 - beta) * n + beta * n_new;
  }
  return torch::relu(gnn_dec_(n));
}

namespace {
// For every (scene b, agent i, segment l) the row (b * L + l) * P + k of the segment's valid
// point k nearest to agent i (k = 0 when the segment has none). A plain loop rather than
// [B, A, L, P] tensor ops: no gradient is needed for the argmin, and the tensor version
// allocated and swept a million-element tensor six times per policy step.
torch::Tensor nearest_point_rows_impl(const torch::Tensor& points, const torch::Tensor& point_mask,
                                      const torch::Tensor& states) {
  const auto pts = points.to(torch::kFloat32).contiguous(), pm = point_mask.to(torch::kFloat32).contiguous();
  const auto st = states.detach().to(torch::kFloat32).contiguous();
  const long b = pts.size(0), l = pts.size(1), p = pts.size(2), a = st.size(1);
  auto out = torch::empty({b * a * l}, torch::kLong);
  const float* P = pts.data_ptr<float>();
  const float* M = pm.data_ptr<float>();
  const float* S = st.data_ptr<float>();
  long* O = out.data_ptr<long>();
  for (long bi = 0; bi < b; ++bi)
    for (long ai = 0; ai < a; ++ai) {
      const float x = S[(bi * a + ai) * kStateDim + kX], y = S[(bi * a + ai) * kStateDim + kY];
      for (long li = 0; li < l; ++li) {
        const long row0 = (bi * l + li) * p;
        long best = 0;
        float best_d = std::numeric_limits<float>::infinity();
        for (long k = 0; k < p; ++k) {
          if (M[row0 + k] < 0.5f) continue;
          const float dx = P[(row0 + k) * 2] - x, dy = P[(row0 + k) * 2 + 1] - y;
          const float d = dx * dx + dy * dy;
          if (d < best_d) best_d = d, best = k;
        }
        O[(bi * a + ai) * l + li] = row0 + best;
      }
    }
  return out;
}
}  // namespace

torch::Tensor ImapNetImpl::nearest_point_rows(const MapEncoding& map, const torch::Tensor& states) const {
  return nearest_point_rows_impl(map.points_xy, map.point_mask, states);
}

// MapAttention over agent-relative geometry. The nearest point of each segment is found without
// gradient (an argmin) and gathered with it, so the geometry stays differentiable in the agent's
// state; logits = query . key + a learnt geometry score - distance / map_prior_m; values = the
// segment's embedding + a linear map of its geometry.
torch::Tensor ImapNetImpl::local_map_attention(const torch::Tensor& query, const torch::Tensor& s,
                                               const torch::Tensor& mask, const MapEncoding& map) {
  const auto& c = config_;
  const long b = s.size(0), a = s.size(1), l = map.points.size(1);
  auto ax = s.select(-1, kX), ay = s.select(-1, kY), co = s.select(-1, kCos), si = s.select(-1, kSin);
  const torch::Tensor flat = nearest_point_rows(map, s);                   // [B * A * L]
  auto pick = [&](const torch::Tensor& t) { return t.reshape({-1, 2}).index_select(0, flat).view({b, a, l, 2}); };
  auto q = pick(map.points), u = pick(map.dirs);
  auto dx = q.select(-1, 0) - ax.unsqueeze(-1), dy = q.select(-1, 1) - ay.unsqueeze(-1);  // [B, A, L]
  auto cc = co.unsqueeze(-1), ss = si.unsqueeze(-1);
  auto lx = cc * dx + ss * dy, ly = cc * dy - ss * dx;
  auto ux = cc * u.select(-1, 0) + ss * u.select(-1, 1), uy = cc * u.select(-1, 1) - ss * u.select(-1, 0);
  auto d = (dx * dx + dy * dy + 1e-4).sqrt();
  auto geo = torch::stack({torch::tanh(lx / 20.0), torch::tanh(ly / 5.0), ux, uy, torch::exp(-d / 5.0)}, -1);
  auto logits = torch::matmul(map_q_(query), map.key.transpose(-1, -2)) / std::sqrt(static_cast<double>(c.embed));
  logits = logits + map_geo2_(torch::relu(map_geo1_(geo))).squeeze(-1) - d / c.map_prior_m +
           logit_bias(map.mask).unsqueeze(1);
  auto w = torch::softmax(logits, -1);                                       // [B, A, L]
  auto out = torch::matmul(w, map.value) + map_geo_value_((w.unsqueeze(-1) * geo).sum(2));
  auto any = (map.mask.sum(-1) > 0).to(out.scalar_type()).view({-1, 1, 1});
  if (stats_) record_map_stats(w, d, s, mask, map.mask);
  return out * any;
}

torch::Tensor ImapNetImpl::map_attention(const torch::Tensor& query, const MapEncoding& map) {
  const auto& c = config_;
  auto q = map_q_(query);                                    // [B, A, e]
  const auto& k = map.key;    // [B, L, e]
  const auto& v = map.value;
  auto logits = torch::matmul(q, k.transpose(-1, -2)) / std::sqrt(static_cast<double>(c.embed));
  logits = logits + logit_bias(map.mask).unsqueeze(1);
  auto out = torch::matmul(torch::softmax(logits, -1), v);
  auto any = (map.mask.sum(-1) > 0).to(out.scalar_type()).view({-1, 1, 1});  // no map: zeros
  return out * any;
}

namespace {
bool autograd_off() { return c10::InferenceMode::is_enabled() || !torch::GradMode::is_enabled(); }
}  // namespace

bool ImapNetImpl::uses_fast_step(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& mask,
                                 const torch::Tensor& hidden, const MapEncoding& map) const {
  return autograd_off() && FastImapStep::supports(*this, states, attr, mask, hidden, map);
}

PolicyStep ImapNetImpl::step(const torch::Tensor& states, const torch::Tensor& attr,
                             const torch::Tensor& mask, const torch::Tensor& hidden,
                             const MapEncoding& map) {
  // At inference the many small ops of torch_step dominate (fast_step.h says where the time
  // goes); with autograd on, torch_step records the graph the trainer needs.
  if (autograd_off())
    if (auto out = FastImapStep::try_step(*this, states, attr, mask, hidden, map)) return std::move(*out);
  return torch_step(states, attr, mask, hidden, map);
}

PolicyStep ImapNetImpl::torch_step(const torch::Tensor& states, const torch::Tensor& attr,
                                   const torch::Tensor& mask, const torch::Tensor& hidden,
                                   const MapEncoding& map) {
  const auto& c = config_;
  const long b = states.size(0), a = states.size(1);
  // Masked agents enter as zeros, so nothing about them (not even a -10000 filler) leaks.
  auto m = mask.unsqueeze(-1);
  auto s = states * m;
  auto feats = agent_features(s, attr) * m;
  torch::Tensor input;
  if (c.local) {
    input = local_input(s, feats, mask, hidden, map);
  } else if (c.variant == Variant::kNoInteract) {
    input = torch::relu(solo2_(torch::relu(solo1_(feats))));
  } else {
    auto inter = inter_gnn(s, feats, mask);
    auto intent = intent_attention(hidden, mask);
    torch::Tensor mapped;
    if (c.variant == Variant::kMap && map.embedding.defined())
      mapped = map_attention(inter, map);
    else
      mapped = torch::zeros_like(inter);
    input = torch::cat({inter, intent, mapped}, -1);
  }
  auto h_new = gru_(input.reshape({b * a, 3 * c.embed}), hidden.reshape({b * a, c.hidden}))
                   .view({b, a, c.hidden});
  PolicyStep out;
  out.hidden = torch::where(m > 0.5, h_new, hidden);
  out.mu = head3_(torch::tanh(head2_(torch::tanh(head1_(out.hidden)))));
  return out;
}

torch::Tensor ImapNetImpl::local_input(const torch::Tensor& s, const torch::Tensor& feats, const torch::Tensor& mask,
                                       const torch::Tensor& hidden, const MapEncoding& map) {
  auto solo = torch::relu(solo2_(torch::relu(solo1_(feats))));
  if (config_.variant == Variant::kNoInteract) return solo;
  const PairGeometry geo = pair_geometry(s, mask);
  auto inter = local_inter_gnn(feats, geo);
  auto intent = intent_attention(hidden, mask, geo.distance);
  torch::Tensor mapped;
  if (config_.variant == Variant::kMap && map.points.defined())
    mapped = local_map_attention(inter, s, mask, map);
  else
    mapped = torch::zeros_like(inter);
  return solo + torch::cat({inter, intent, mapped}, -1);
}

void ImapNetImpl::record_map_stats(const torch::Tensor& w, const torch::Tensor& d, const torch::Tensor& s,
                                   const torch::Tensor& mask, const torch::Tensor& segment_mask) {
  torch::NoGradGuard no_grad;
  auto counted = (mask > 0.5).logical_and(s.select(-1, kSpeed) > 1.0);  // [B, A]
  auto segments = segment_mask.sum(-1, true).expand_as(mask);            // [B, A]
  counted = counted.logical_and(segments > 1.5);
  const long n = counted.sum().item<long>();
  if (n == 0) return;
  auto entropy = -(w * torch::log(w.clamp_min(1e-30))).sum(-1);
  auto [top, arg] = w.max(-1);
  auto top_d = d.gather(-1, arg.unsqueeze(-1)).squeeze(-1);
  stats_->map_entropy += entropy.masked_select(counted).sum().item<double>();
  stats_->map_uniform_entropy += torch::log(segments).masked_select(counted).sum().item<double>();
  stats_->map_top_weight += top.masked_select(counted).sum().item<double>();
  stats_->map_top_within_2m += (top_d < 2.0).masked_select(counted).sum().item<double>();
  stats_->map_agents += n;
}

torch::Tensor ImapNetImpl::action(const torch::Tensor& mu, ActionMode mode,
                                  std::optional<torch::Generator> generator) const {
  if (mode == ActionMode::kMean) return torch::tanh(mu) * bounds_;
  IMAPSIM_CHECK(generator.has_value(), "sampling mode needs a seeded generator");
  auto eps = at::randn(mu.sizes(), *generator, mu.options());
  return torch::tanh(mu + torch::exp(log_std_) * eps) * bounds_;
}

}  // namespace imapsim::imap
