#include "agents/imap/trainer.h"

#include "agents/imap/distributed.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <sstream>

#include <nlohmann/json.hpp>

#include "agents/imap/model_io.h"
#include "agents/imap/rollout.h"
#include "agents/imap/torch_unicycle.h"
#include "env/core/error.h"

namespace imapsim::imap {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path checkpoint_path(const fs::path& out) { return out.string() + ".ckpt"; }
fs::path csv_path(const fs::path& out) { return out.string() + ".csv"; }

namespace {

constexpr double kPi = 3.14159265358979323846;

torch::Tensor huber(const torch::Tensor& x, double delta) {
  auto ax = x.abs();
  return torch::where(ax < delta, 0.5 * x * x, delta * (ax - 0.5 * delta));
}

// Wrapped heading difference from (cos, sin) pairs: never from unwrapped angles.
torch::Tensor heading_error(const torch::Tensor& p, const torch::Tensor& t) {
  auto pc = p.select(-1, kCos), ps = p.select(-1, kSin), tc = t.select(-1, kCos), ts = t.select(-1, kSin);
  auto y = ps * tc - pc * ts, x = pc * tc + ps * ts;
  // Padded samples are all zero: atan2(0, 0) has a NaN gradient that a later mask cannot undo
  // (0 * NaN = NaN), so move them off the origin first.
  auto degenerate = (x.abs() + y.abs()) < 1e-12;
  return torch::atan2(y, torch::where(degenerate, torch::ones_like(x), x));
}

struct Forward {
  torch::Tensor loss;
  torch::Tensor pred;    // [B, A, H, 5]
  torch::Tensor target;  // [B, A, H, 5]
  torch::Tensor valid;   // [B, A, H] (present at t0 and valid at the step)
};

struct LossTerms {
  double huber_delta = 1.0, heading_weight = 1.0, moving_weight = 1.0, collision_weight = 0.0;
  double headway_weight = 0.0, headway_time_s = 0.5, headway_gap_m = 1.0;
};

Forward forward(ImapNet& net, const SceneTensors& batch, const WindowConfig& w, const LossTerms& lt) {
  const int current = w.history_steps;
  auto enc = encode_history(net, batch, current, w.history_steps);
  RolloutOptions opt;
  opt.horizon = w.horizon;
  const bool forcing = batch.forced.defined();
  if (forcing) {
    opt.forced_mask = batch.forced * enc.mask;
    opt.forced_states = batch.states.narrow(2, current + 1, w.horizon);
  }
  auto res = rollout(net, enc, opt);
  Forward f;
  f.pred = res.states;
  f.target = batch.states.narrow(2, current + 1, w.horizon);
  f.valid = batch.valid.narrow(2, current + 1, w.horizon) * enc.mask.unsqueeze(-1);
  if (forcing) f.valid = f.valid * (1.0 - batch.forced).unsqueeze(-1);  // no loss on given agents
  if (lt.moving_weight != 1.0) {
    auto moving = (enc.state0.select(-1, kSpeed) > 1.0).to(f.pred.scalar_type());
    auto weight = 1.0 + (lt.moving_weight - 1.0) * moving;
    f.loss = weighted_imitation_loss(f.pred, f.target, f.valid, weight, lt.huber_delta, lt.heading_weight);
  } else {
    f.loss = imitation_loss(f.pred, f.target, f.valid, lt.huber_delta, lt.heading_weight);
  }
  if (lt.collision_weight > 0.0)
    f.loss = f.loss + lt.collision_weight * collision_loss(f.pred, batch.attr, enc.mask, batch.forced, enc.state0);
  if (lt.headway_weight > 0.0)
    f.loss = f.loss + lt.headway_weight * headway_loss(f.pred, batch.attr, enc.mask, batch.forced, enc.state0,
                                                       lt.headway_time_s, lt.headway_gap_m);
  return f;
}

LossTerms loss_terms(const TrainConfig& c) {
  return {c.huber_delta, c.heading_weight, c.moving_weight, c.collision_weight,
          c.headway_weight, c.headway_time_s, c.headway_gap_m};
}

// Per circle pair overlap [B, i, j, (H,) 3, 3] -> squared depth summed over the circle pairs.
torch::Tensor circle_overlap(const torch::Tensor& s, const torch::Tensor& attr) {
  // s [B, A, H, 5] -> centres [B, A, H, 3, 2]
  auto length = attr.select(-1, 0), width = attr.select(-1, 1);
  auto off = (0.5 * length - 0.5 * width).clamp_min(0.0).view({s.size(0), s.size(1), 1, 1});
  auto k = torch::tensor({-1.0f, 0.0f, 1.0f}, s.options()).view({1, 1, 1, 3});
  auto cx = s.select(-1, kX).unsqueeze(-1) + k * off * s.select(-1, kCos).unsqueeze(-1);
  auto cy = s.select(-1, kY).unsqueeze(-1) + k * off * s.select(-1, kSin).unsqueeze(-1);
  auto r = (0.4 * width).view({s.size(0), s.size(1), 1, 1});
  // [B, i, j, H, 3 (i's circle), 3 (j's circle)]
  auto dx = cx.unsqueeze(2).unsqueeze(-1) - cx.unsqueeze(1).unsqueeze(-2);
  auto dy = cy.unsqueeze(2).unsqueeze(-1) - cy.unsqueeze(1).unsqueeze(-2);
  auto d = (dx * dx + dy * dy + 1e-6).sqrt();
  auto rr = r.unsqueeze(2).unsqueeze(-1) + r.unsqueeze(1).unsqueeze(-2);  // [B, i, j, 1, 1, 1]
  return torch::relu(rr - d).pow(2).sum({-1, -2});                      // [B, i, j, H]
}

torch::Tensor collision_pair_mask(const torch::Tensor& attr, const torch::Tensor& present, const torch::Tensor& forced,
                                  const torch::Tensor& start) {
  const long a = attr.size(1);
  auto solid = present * (1.0 - attr.select(-1, 2 + static_cast<int>(AgentType::kPedestrian)));
  auto pair = solid.unsqueeze(2) * solid.unsqueeze(1) * (1.0 - torch::eye(a, attr.options()));
  if (forced.defined()) pair = pair * (1.0 - forced.unsqueeze(2) * forced.unsqueeze(1));
  torch::NoGradGuard no_grad;
  auto at_start = circle_overlap(start.unsqueeze(2), attr).squeeze(-1);  // [B, i, j]
  return pair * (at_start <= 0.0).to(attr.scalar_type());
}

// Linear warm-up over min(warmup_steps, total / 10) steps (short runs still decay), then cosine
// decay to final_lr_ratio * lr at the last step.
double lr_at(const TrainConfig& c, long step, long total) {
  const long warm = std::max<long>(1, std::min<long>(c.warmup_steps, total / 10));
  if (step < warm) return c.lr * static_cast<double>(step + 1) / warm;
  const double span = std::max<long>(1, total - warm);
  const double x = std::min(1.0, static_cast<double>(step - warm) / span);
  return c.lr * (c.final_lr_ratio + (1.0 - c.final_lr_ratio) * 0.5 * (1.0 + std::cos(kPi * x)));
}

std::mt19937_64 derived_rng(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b)};
  return std::mt19937_64(seq);
}

// Sums every parameter's gradient and the step's loss over the ranks (one flat buffer: one
// collective per step), then divides by nothing more: each rank's loss was already divided by
// the number of non-empty slices, so the sum is the mean DDP takes.
void allreduce_gradients(ProcessGroup& group, torch::nn::Module& net, double& loss, long step) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> parts;
  auto params = net.parameters();
  for (auto& p : params) parts.push_back(p.grad().defined() ? p.grad().reshape({-1}) : torch::zeros({p.numel()}, p.options()));
  parts.push_back(torch::full({1}, loss, torch::kFloat64).to(params.front().scalar_type()));
  torch::Tensor flat = torch::cat(parts);
  group.allreduce_sum(flat, "the gradient all-reduce of step " + std::to_string(step + 1));
  std::int64_t at = 0;
  for (auto& p : params) {
    auto piece = flat.narrow(0, at, p.numel()).view_as(p);
    if (p.grad().defined()) p.mutable_grad().copy_(piece);
    else p.mutable_grad() = piece.clone();
    at += p.numel();
  }
  loss = flat[at].item<double>();
}

std::string format_duration(double s) {
  std::ostringstream o;
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600) o << t / 3600 << "h" << std::setw(2) << std::setfill('0') << (t / 60) % 60 << "m";
  else if (t >= 60) o << t / 60 << "m" << std::setw(2) << std::setfill('0') << t % 60 << "s";
  else o << t << "s";
  return o.str();
}

const char* kCsvHeader =
    "epoch,step,train_loss,val_loss,val_ade_m,val_fde_m,val_agents,val_ade_moving_m,"
    "val_fde_moving_m,cv_ade_moving_m,cv_fde_moving_m,val_moving,lr,seconds,val_collision_rate,"
    "map_entropy,map_uniform_entropy,map_top_weight,map_top_within_2m";

std::string csv_row(const EpochRecord& r) {
  std::ostringstream o;
  o << std::setprecision(6) << r.epoch << ',' << r.step << ',' << r.train_loss << ',' << r.val.loss << ','
    << r.val.ade_m << ',' << r.val.fde_m << ',' << r.val.agents << ',' << r.val.ade_moving_m << ','
    << r.val.fde_moving_m << ',' << r.val.cv_ade_moving_m << ',' << r.val.cv_fde_moving_m << ','
    << r.val.moving << ',' << r.lr << ',' << std::setprecision(4) << r.seconds << ',' << r.val.collision_rate
    << ',' << r.val.map_entropy << ',' << r.val.map_uniform_entropy << ',' << r.val.map_top_weight << ','
    << r.val.map_top_within_2m;
  return o.str();
}

json to_json(const EpochRecord& r) {
  return {{"epoch", r.epoch}, {"step", r.step}, {"train_loss", r.train_loss}, {"lr", r.lr},
          {"seconds", r.seconds}, {"val_loss", r.val.loss}, {"val_ade_m", r.val.ade_m},
          {"val_fde_m", r.val.fde_m}, {"val_agents", r.val.agents},
          {"val_ade_moving_m", r.val.ade_moving_m}, {"val_fde_moving_m", r.val.fde_moving_m},
          {"cv_ade_moving_m", r.val.cv_ade_moving_m}, {"cv_fde_moving_m", r.val.cv_fde_moving_m},
          {"val_moving", r.val.moving}, {"val_collision_rate", r.val.collision_rate},
          {"map_entropy", r.val.map_entropy}, {"map_uniform_entropy", r.val.map_uniform_entropy},
          {"map_top_weight", r.val.map_top_weight}, {"map_top_within_2m", r.val.map_top_within_2m}};
}

EpochRecord from_json(const json& j) {
  EpochRecord r;
  r.epoch = j.at("epoch").get<int>(), r.step = j.at("step").get<long>();
  r.train_loss = j.at("train_loss").get<double>(), r.lr = j.at("lr").get<double>();
  r.seconds = j.at("seconds").get<double>();
  r.val.loss = j.at("val_loss").get<double>(), r.val.ade_m = j.at("val_ade_m").get<double>();
  r.val.fde_m = j.at("val_fde_m").get<double>(), r.val.agents = j.at("val_agents").get<long>();
  r.val.ade_moving_m = j.at("val_ade_moving_m").get<double>();
  r.val.fde_moving_m = j.at("val_fde_moving_m").get<double>();
  r.val.cv_ade_moving_m = j.at("cv_ade_moving_m").get<double>();
  r.val.cv_fde_moving_m = j.at("cv_fde_moving_m").get<double>();
  r.val.moving = j.at("val_moving").get<long>();
  // Fields added with the local architecture; older checkpoints lack them.
  auto optional = [&](const char* key, double& out) {
    if (j.contains(key)) out = j.at(key).get<double>();
  };
  optional("val_collision_rate", r.val.collision_rate), optional("map_entropy", r.val.map_entropy);
  optional("map_uniform_entropy", r.val.map_uniform_entropy), optional("map_top_weight", r.val.map_top_weight);
  optional("map_top_within_2m", r.val.map_top_within_2m);
  return r;
}

void write_csv(const fs::path& path, const std::vector<EpochRecord>& rows) {
  std::ofstream f(path, std::ios::trunc);
  if (!f) IMAPSIM_FAIL(path.string(), ": cannot write the training log");
  f << kCsvHeader << "\n";
  for (const auto& r : rows) f << csv_row(r) << "\n";
}

void draw_progress(int epoch, int epochs, long done, long total, double loss, double elapsed_s) {
  const int width = 30;
  const int filled = total > 0 ? static_cast<int>(width * done / total) : width;
  const double eta = done > 0 ? elapsed_s / done * (total - done) : 0.0;
  std::cerr << "\repoch " << epoch << "/" << epochs << " [" << std::string(filled, '#')
            << std::string(width - filled, '.') << "] " << done << "/" << total << " loss "
            << std::fixed << std::setprecision(4) << loss << " ETA " << format_duration(eta) << "   "
            << std::defaultfloat << std::flush;
}

}  // namespace

torch::Tensor imitation_loss(const torch::Tensor& pred, const torch::Tensor& target,
                             const torch::Tensor& valid, double delta, double hw) {
  // Invalid targets are zero in the tensors; masking the difference (not the value) keeps them
  // out of the loss and its gradient.
  auto d = pred.narrow(-1, 0, 2) - target.narrow(-1, 0, 2);
  auto per = huber(d, delta).sum(-1) + hw * huber(heading_error(pred, target), delta);
  auto masked = torch::where(valid > 0.5, per, torch::zeros_like(per));
  return masked.sum() / valid.sum().clamp_min(1.0);
}

torch::Tensor weighted_imitation_loss(const torch::Tensor& pred, const torch::Tensor& target,
                                      const torch::Tensor& valid, const torch::Tensor& agent_weight, double delta,
                                      double hw) {
  auto d = pred.narrow(-1, 0, 2) - target.narrow(-1, 0, 2);
  auto per = huber(d, delta).sum(-1) + hw * huber(heading_error(pred, target), delta);
  auto w = torch::where(valid > 0.5, agent_weight.unsqueeze(-1).expand_as(valid), torch::zeros_like(valid));
  auto masked = torch::where(valid > 0.5, per, torch::zeros_like(per));
  return (masked * w).sum() / w.sum().clamp_min(1e-6);
}

torch::Tensor collision_loss(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& present,
                             const torch::Tensor& forced, const torch::Tensor& start) {
  auto pen = circle_overlap(states, attr);                                  // [B, i, j, H]
  auto pair = collision_pair_mask(attr, present, forced, start).unsqueeze(-1);
  // Each unordered pair appears twice (i, j) and (j, i): halve.
  return 0.5 * (pen * pair).sum() / (present.sum() * states.size(2)).clamp_min(1.0);
}

namespace {

// [B, i, j, H]: how far follower i (states [B, A, H, 5]) is inside its desired gap to leader j
// (the same layout), times the lateral gate; 0 when j is not ahead in i's lane. Only positions
// and the follower's speed carry gradients: the gate, "ahead" and the follower's heading are
// constants, so the penalty asks the follower to slow down, not to swerve.
torch::Tensor headway_violation(const torch::Tensor& follower, const torch::Tensor& leader, const torch::Tensor& attr,
                                double time_s, double gap_m) {
  auto fi = follower.unsqueeze(2), lj = leader.unsqueeze(1);  // [B, i, 1, H, 5], [B, 1, j, H, 5]
  auto dx = lj.select(-1, kX) - fi.select(-1, kX), dy = lj.select(-1, kY) - fi.select(-1, kY);
  auto c = fi.select(-1, kCos).detach(), s = fi.select(-1, kSin).detach();
  auto lon = c * dx + s * dy, lat = c * dy - s * dx;  // [B, i, j, H]
  auto length = attr.select(-1, 0), width = attr.select(-1, 1);
  auto half_length = (0.5 * (length.unsqueeze(2) + length.unsqueeze(1))).unsqueeze(-1);  // [B, i, j, 1]
  auto half_width = (0.5 * (width.unsqueeze(2) + width.unsqueeze(1))).unsqueeze(-1);
  torch::Tensor gate;
  {
    torch::NoGradGuard no_grad;
    gate = (1.0 - (lat.abs() - half_width).clamp_min(0.0)).clamp_min(0.0) * (lon > 0.0).to(lon.scalar_type());
  }
  auto desired = gap_m + time_s * fi.select(-1, kSpeed).clamp_min(0.0);
  return torch::relu(desired - (lon - half_length)) * gate;
}

}  // namespace

torch::Tensor headway_loss(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& present,
                           const torch::Tensor& forced, const torch::Tensor& start, double time_s, double gap_m) {
  auto pair = collision_pair_mask(attr, present, forced, start);  // [B, i, j]
  {
    torch::NoGradGuard no_grad;
    auto s0 = start.unsqueeze(2);  // [B, A, 1, 5]
    pair = pair * (headway_violation(s0, s0, attr, time_s, gap_m).squeeze(-1) <= 0.0).to(attr.scalar_type());
  }
  auto v = headway_violation(states, states.detach(), attr, time_s, gap_m);  // [B, i, j, H]
  // Huber in metres (delta 1): a cut-in several metres inside the gap costs linearly, not
  // quadratically, so the few large violations cannot outweigh the imitation loss.
  auto cost = torch::where(v < 1.0, 0.5 * v * v, v - 0.5);
  return (cost * pair.unsqueeze(-1)).sum() / (present.sum() * states.size(2)).clamp_min(1.0);
}

void PredictionMetrics::add(const SceneTensors& batch, const torch::Tensor& pred_xy, const torch::Tensor& v,
                            double loss) {
  torch::NoGradGuard no_grad;
  const auto& w = w_;
  auto target = batch.states.narrow(2, w.history_steps + 1, w.horizon);
  const double n = v.sum().item<double>();
  loss_sum_ += loss * n, loss_n_ += n;
  auto dist = (pred_xy - target.narrow(-1, 0, 2)).norm(2, -1);  // [B, A, H]
  // Constant speed and heading from t0 (the unicycle with zero action).
  auto s0 = batch.states.select(2, w.history_steps);
  auto k = torch::arange(1, w.horizon + 1, torch::kFloat32).view({1, 1, -1}) * dt_s_;
  auto cvx = s0.select(-1, kX).unsqueeze(-1) + k * (s0.select(-1, kSpeed) * s0.select(-1, kCos)).unsqueeze(-1);
  auto cvy = s0.select(-1, kY).unsqueeze(-1) + k * (s0.select(-1, kSpeed) * s0.select(-1, kSin)).unsqueeze(-1);
  auto cvd = torch::stack({cvx - target.select(-1, kX), cvy - target.select(-1, kY)}, -1).norm(2, -1);
  auto nvalid = v.sum(-1);
  auto ade_agent = (dist * v).sum(-1) / nvalid.clamp_min(1.0);
  auto sel = v.select(-1, w.horizon - 1) > 0.5;  // valid at the last step
  auto full = nvalid > w.horizon - 0.5;
  auto vehicle = batch.attr.select(-1, 2 + static_cast<int>(AgentType::kVehicle)) > 0.5;
  auto moving = full.logical_and(vehicle).logical_and(s0.select(-1, kSpeed) > 1.0)
                    .logical_and(batch.valid.select(2, w.history_steps) > 0.5);
  st_.agents += sel.sum().item<long>();
  ade_ += ade_agent.masked_select(sel).sum().item<double>();
  fde_ += dist.select(-1, w.horizon - 1).masked_select(sel).sum().item<double>();
  st_.moving += moving.sum().item<long>();
  adem_ += ade_agent.masked_select(moving).sum().item<double>();
  fdem_ += dist.select(-1, w.horizon - 1).masked_select(moving).sum().item<double>();
  cvade_ += cvd.mean(-1).masked_select(moving).sum().item<double>();
  cvfde_ += cvd.select(-1, w.horizon - 1).masked_select(moving).sum().item<double>();
}

EvalStats PredictionMetrics::result() const {
  EvalStats st = st_;
  st.loss = loss_n_ > 0 ? loss_sum_ / loss_n_ : 0.0;
  if (st.agents > 0) st.ade_m = ade_ / st.agents, st.fde_m = fde_ / st.agents;
  if (st.moving > 0) {
    st.ade_moving_m = adem_ / st.moving, st.fde_moving_m = fdem_ / st.moving;
    st.cv_ade_moving_m = cvade_ / st.moving, st.cv_fde_moving_m = cvfde_ / st.moving;
  }
  return st;
}

EvalStats evaluate(ImapNet& net, const WindowDataset& data, int batch_size, double delta, double hw) {
  torch::NoGradGuard no_grad;
  PredictionMetrics metrics(data.config(), net->config().dynamics.dt_s);
  AttentionStats attention;
  net->set_attention_stats(&attention);
  double colliding = 0.0, vehicles = 0.0;
  std::vector<std::size_t> idx;
  LossTerms lt;
  lt.huber_delta = delta, lt.heading_weight = hw;
  try {
    for (std::size_t start = 0; start < data.size(); start += batch_size) {
      idx.clear();
      for (std::size_t i = start; i < std::min(data.size(), start + batch_size); ++i) idx.push_back(i);
      const SceneTensors batch = data.batch(idx);
      const Forward f = forward(net, batch, data.config(), lt);
      metrics.add(batch, f.pred.narrow(-1, 0, 2), f.valid, f.loss.item<double>());
      const int current = data.config().history_steps;
      auto present = batch.valid.select(2, current);
      auto start_states = batch.states.select(2, current);
      auto pair = collision_pair_mask(batch.attr, present, torch::Tensor(), start_states);
      auto hit = ((circle_overlap(f.pred, batch.attr) * pair.unsqueeze(-1)).sum({2, 3}) > 0.0);  // [B, A]
      auto solid = present * (1.0 - batch.attr.select(-1, 2 + static_cast<int>(AgentType::kPedestrian)));
      colliding += (hit.to(solid.scalar_type()) * solid).sum().item<double>();
      vehicles += solid.sum().item<double>();
    }
  } catch (...) {
    net->set_attention_stats(nullptr);
    throw;
  }
  net->set_attention_stats(nullptr);
  EvalStats st = metrics.result();
  st.collision_rate = vehicles > 0 ? colliding / vehicles : 0.0;
  if (attention.map_agents > 0) {
    const double n = static_cast<double>(attention.map_agents);
    st.map_entropy = attention.map_entropy / n, st.map_uniform_entropy = attention.map_uniform_entropy / n;
    st.map_top_weight = attention.map_top_weight / n, st.map_top_within_2m = attention.map_top_within_2m / n;
  }
  return st;
}

void check_train_inputs(const TrainConfig& c, const WindowDataset& train, const WindowDataset& val) {
  if (c.out.empty()) IMAPSIM_FAIL("train: no output path (--out)");
  if (train.size() == 0) IMAPSIM_FAIL("train: the training data holds no window with a 3 s future");
  if (val.size() == 0) IMAPSIM_FAIL("train: the validation data holds no window with a 3 s future");
  if (c.batch_size < 1 || c.epochs < 1) IMAPSIM_FAIL("train: batch size ", c.batch_size, " and epochs ", c.epochs, " must be >= 1");
  if (c.threads < 1) IMAPSIM_FAIL("train: --threads ", c.threads, " must be >= 1");
  if (!c.resume && !c.force && (fs::exists(c.out) || fs::exists(checkpoint_path(c.out))))
    IMAPSIM_FAIL(c.out.string(), ": model file already exists; pass --force to overwrite it or --resume to continue");
}

TrainResult train_imap(const TrainConfig& config, const WindowDataset& train, const WindowDataset& val,
                       std::ostream* log) {
  check_train_inputs(config, train, val);
  TrainConfig c = config;
  if (c.nlls && c.augment.nlls_probability <= 0.0) c.augment.nlls_probability = 0.1;
  if (!c.nlls) c.augment.nlls_probability = 0.0;
  json record = json::parse(c.record_json.empty() ? "{}" : c.record_json);
  record["nlls"] = c.nlls;
  c.record_json = record.dump();
  torch::set_num_threads(c.threads);
  // LibTorch initialises parameters from its global generator: seed it right before building.
  torch::manual_seed(c.seed);
  TrainResult result;
  result.net = ImapNet(c.model);
  ImapNet& net = result.net;
  if (c.init) {
    if (c.resume) IMAPSIM_FAIL("train: --init and --resume exclude each other (a checkpoint already holds the weights)");
    LoadedModel start = load_model(*c.init);
    if (start.config.variant != c.model.variant || start.config.local != c.model.local)
      IMAPSIM_FAIL(c.init->string(), ": a ", to_string(start.config.variant), start.config.local ? " (local)" : " (paper)",
                   " model; --init needs the ", to_string(c.model.variant), c.model.local ? " (local)" : " (paper)",
                   " variant being trained");
    torch::NoGradGuard no_grad;
    const auto from = start.net->named_parameters(), from_buffers = start.net->named_buffers();
    for (auto& p : net->named_parameters()) p.value().copy_(from[p.key()]);
    for (auto& b : net->named_buffers()) b.value().copy_(from_buffers[b.key()]);
    record["init"] = c.init->string();
    c.record_json = record.dump();
  }
  TrainHooks hooks;
  hooks.module = net.ptr().get();
  hooks.loss = [&](const SceneTensors& batch) { return forward(net, batch, c.window, loss_terms(c)).loss; };
  hooks.evaluate = [&](const WindowDataset& data, int batch_size) {
    return evaluate(net, data, batch_size, c.huber_delta, c.heading_weight);
  };
  hooks.save_model = [&](const fs::path& out, const std::string& rec) { save_model(out, net, c.window, rec); };
  hooks.header_json = header_json(c.model, c.window, "{}");
  hooks.check_resume = [&](const std::string& header, const std::string& where) {
    ImapConfig saved;
    WindowConfig saved_window;
    parse_header_json(header, where, &saved, &saved_window, nullptr);
    if (saved.variant != c.model.variant)
      IMAPSIM_FAIL(where, ": checkpoint variant '", to_string(saved.variant), "' differs from --variant '",
                   to_string(c.model.variant), "'");
  };
  TrainHistory h = run_training(c, hooks, train, val, log);
  result.epochs = std::move(h.epochs);
  result.best_epoch = h.best_epoch;
  return result;
}

TrainHistory run_training(const TrainConfig& c, const TrainHooks& hooks, const WindowDataset& train,
                          const WindowDataset& val, std::ostream* log) {
  check_train_inputs(c, train, val);
  if (!hooks.module || !hooks.loss || !hooks.evaluate || !hooks.save_model || !hooks.check_resume)
    IMAPSIM_FAIL("train: incomplete training hooks (a programming error)");
  torch::set_num_threads(c.threads);
  torch::nn::Module& net = *hooks.module;
  TrainHistory result;
  torch::optim::Adam opt(net.parameters(), torch::optim::AdamOptions(c.lr));

  const long per_epoch_all = static_cast<long>((train.size() + c.batch_size - 1) / c.batch_size);
  const long per_epoch = c.steps_per_epoch > 0 ? std::min<long>(c.steps_per_epoch, per_epoch_all) : per_epoch_all;
  const long total = per_epoch * c.epochs;
  int first_epoch = 1;
  long step = 0;
  double best_fde = std::numeric_limits<double>::infinity();
  if (c.resume) {
    torch::serialize::InputArchive ar;
    try {
      ar.load_from(c.resume->string());
    } catch (const c10::Error& e) {
      IMAPSIM_FAIL(c.resume->string(), ": cannot read checkpoint (", e.what_without_backtrace(), ")");
    }
    c10::IValue state;
    if (!ar.try_read("train_state", state) || !state.isString())
      IMAPSIM_FAIL(c.resume->string(), ": not an imapsim training checkpoint");
    const json st = json::parse(state.toStringRef());
    hooks.check_resume(st.at("header").dump(), c.resume->string());
    torch::serialize::InputArchive model_ar, opt_ar;
    ar.read("model", model_ar), ar.read("optimizer", opt_ar);
    net.load(model_ar);
    opt.load(opt_ar);
    step = st.at("step").get<long>();
    first_epoch = st.at("epoch").get<int>() + 1;
    best_fde = st.at("best_fde").get<double>();
    result.best_epoch = st.at("best_epoch").get<int>();
    for (const auto& r : st.at("history")) result.epochs.push_back(from_json(r));
  }

  const AugmentConfig& aug = c.augment;
  const int shards = c.group ? c.group->world_size() : c.grad_shards;
  if (shards < 1) IMAPSIM_FAIL("train: --grad-shards ", shards, " must be >= 1");
  const bool root = !c.group || c.group->rank() == 0;
  // Slice 0 draws the augmentation stream of the whole batch in one-process training, so that
  // shards = 1 is the training as it always was; slice k > 0 has its own.
  auto shard_rng = [&](int epoch, long bi, int k) {
    const std::uint64_t seed = k == 0 ? c.seed : c.seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(k);
    return derived_rng(seed, static_cast<std::uint64_t>(epoch), static_cast<std::uint64_t>(bi) + 1);
  };
  const auto t_start = std::chrono::steady_clock::now();
  for (int epoch = first_epoch; epoch <= c.epochs; ++epoch) {
    const auto t_epoch = std::chrono::steady_clock::now();
    std::vector<std::size_t> order(train.size());
    std::iota(order.begin(), order.end(), 0);
    auto shuffle_rng = derived_rng(c.seed, static_cast<std::uint64_t>(epoch), 0);
    std::shuffle(order.begin(), order.end(), shuffle_rng);
    net.train();
    double loss_sum = 0.0;
    double lr = c.lr;
    long windows = 0;
    for (long bi = 0; bi < per_epoch; ++bi) {
      const std::size_t from = static_cast<std::size_t>(bi) * c.batch_size;
      const std::size_t to = std::min(order.size(), from + c.batch_size);
      lr = lr_at(c, step, total);
      for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
      opt.zero_grad();
      // The slices of this step's batch (one, unless data-parallel); each non-empty one adds
      // its loss / (number of non-empty slices), so the gradient is the mean of theirs.
      const std::size_t n = to - from;
      auto slice = [&](int k) {
        const std::size_t a = from + n * k / shards, b = from + n * (k + 1) / shards;
        return std::span<const std::size_t>(order.data() + a, b - a);
      };
      int nonempty = 0;
      for (int k = 0; k < shards; ++k) nonempty += slice(k).empty() ? 0 : 1;
      double step_loss = 0.0;
      for (int k = 0; k < shards; ++k) {
        if (c.group && k != c.group->rank()) continue;
        const auto idx = slice(k);
        if (idx.empty()) continue;
        auto aug_rng = shard_rng(epoch, bi, k);
        const SceneTensors batch = train.batch(idx, &aug_rng, aug);
        torch::Tensor loss = hooks.loss(batch);
        if (nonempty > 1) loss = loss / static_cast<double>(nonempty);
        loss.backward();
        step_loss += loss.item<double>();
      }
      if (c.group) {
        allreduce_gradients(*c.group, net, step_loss, step);
      } else if (shards > 1) {
        // As the ranks do: every parameter gets a gradient, zero where no slice reached it, so
        // that clipping sees the same list of gradients (its norm is summed in list order).
        torch::NoGradGuard no_grad;
        for (auto& p : net.parameters())
          if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
      }
      torch::nn::utils::clip_grad_norm_(net.parameters(), c.clip_norm);
      opt.step();
      ++step;
      windows += static_cast<long>(n);
      loss_sum += step_loss;
      if (c.progress && root)
        draw_progress(epoch, c.epochs, bi + 1, per_epoch, loss_sum / (bi + 1),
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_epoch).count());
    }
    const double train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_epoch).count();
    if (c.progress && root) std::cerr << "\n";
    net.eval();
    EpochRecord rec;
    rec.epoch = epoch, rec.step = step, rec.lr = lr, rec.train_loss = loss_sum / std::max<long>(1, per_epoch);
    rec.windows_per_s = train_s > 0 ? windows / train_s : 0.0;
    // Only rank 0 validates and writes; the others go on to the next epoch and wait for it at
    // the first all-reduce.
    if (!root) {
      result.epochs.push_back(rec);
      if (c.stop_after_epoch > 0 && epoch >= c.stop_after_epoch) break;
      continue;
    }
    rec.val = hooks.evaluate(val, c.batch_size);
    rec.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_epoch).count();
    result.epochs.push_back(rec);
    const double score = c.select_on_moving ? rec.val.fde_moving_m : rec.val.fde_m;
    const bool best = score < best_fde;
    if (best) {
      best_fde = score, result.best_epoch = epoch;
      json record = json::parse(c.record_json.empty() ? "{}" : c.record_json);
      record["epoch"] = epoch, record["seed"] = c.seed;
      double train_seconds = 0.0;  // over every epoch so far, resumed ones included
      for (const auto& r : result.epochs) train_seconds += r.seconds;
      record["train_seconds"] = train_seconds;
      record["val"] = to_json(rec);
      hooks.save_model(c.out, record.dump());
    }
    // Checkpoint after the epoch: model, optimizer (with Adam's moments and step counts) and
    // the history; the data order and augmentation derive from (seed, epoch, batch), so a
    // resumed run continues exactly as an uninterrupted one.
    {
      torch::serialize::OutputArchive ar, model_ar, opt_ar;
      net.save(model_ar);
      opt.save(opt_ar);
      ar.write("model", model_ar);
      ar.write("optimizer", opt_ar);
      json st;
      st["header"] = json::parse(hooks.header_json);
      st["epoch"] = epoch, st["step"] = step, st["best_fde"] = best_fde, st["best_epoch"] = result.best_epoch;
      st["history"] = json::array();
      for (const auto& r : result.epochs) st["history"].push_back(to_json(r));
      ar.write("train_state", c10::IValue(st.dump()));
      const fs::path ck = checkpoint_path(c.out), tmp = ck.string() + ".tmp";
      ar.save_to(tmp.string());
      fs::rename(tmp, ck);
    }
    write_csv(csv_path(c.out), result.epochs);
    if (log) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      const int done = epoch - first_epoch + 1;
      *log << "epoch " << epoch << "/" << c.epochs << " loss " << std::setprecision(4) << rec.train_loss
           << " val loss " << rec.val.loss << " ADE " << rec.val.ade_m << " FDE " << rec.val.fde_m
           << " | moving vehicles (" << rec.val.moving << ") ADE " << rec.val.ade_moving_m << " FDE "
           << rec.val.fde_moving_m << " (CV " << rec.val.cv_ade_moving_m << " / " << rec.val.cv_fde_moving_m
           << ") collide " << rec.val.collision_rate;
      if (rec.val.map_uniform_entropy > 0)
        *log << " | map attention entropy " << rec.val.map_entropy << " (uniform " << rec.val.map_uniform_entropy
             << ") top " << rec.val.map_top_weight << " within 2 m " << rec.val.map_top_within_2m;
      *log << " | " << std::setprecision(4) << rec.windows_per_s << " windows/s";
      if (c.group) *log << " (" << c.group->world_size() << " ranks)";
      *log << " " << format_duration(rec.seconds) << (best ? " *best" : "") << " ETA "
           << format_duration(elapsed / done * (c.epochs - epoch)) << std::endl;
    }
    if (c.stop_after_epoch > 0 && epoch >= c.stop_after_epoch) break;
  }
  return result;
}

}  // namespace imapsim::imap
