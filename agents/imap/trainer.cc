#include "agents/imap/trainer.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "agents/imap/model_io.h"
#include "agents/imap/rollout.h"
#include "env/core/error.h"
#include "learning/losses.h"
#include "learning/torch_unicycle.h"

namespace imapsim::imap {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Forward {
  torch::Tensor loss;
  torch::Tensor pred;    // [B, A, H, 5]
  torch::Tensor target;  // [B, A, H, 5]
  torch::Tensor valid;   // [B, A, H] (present at t0 and valid at the step)
};

struct LossTerms {
  double huber_delta = 1.0, heading_weight = 1.0, moving_weight = 1.0, collision_weight = 0.0;
  double follower_weight = 1.0;
  double headway_weight = 0.0, headway_time_s = 0.5, headway_gap_m = 1.0;
  double offroad_weight = 0.0, offroad_margin_m = 0.3;
};

Forward forward(ImapNet& net, const learning::SceneTensors& batch, const learning::WindowConfig& w, const LossTerms& lt) {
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
  const bool weigh_followers = lt.follower_weight != 1.0 && batch.reacting.defined();
  if (lt.moving_weight != 1.0 || weigh_followers) {
    auto moving = (enc.state0.select(-1, learning::kSpeed) > 1.0).to(f.pred.scalar_type());
    auto weight = 1.0 + (lt.moving_weight - 1.0) * moving;
    if (weigh_followers) weight = weight * (1.0 + (lt.follower_weight - 1.0) * batch.reacting);
    f.loss = learning::weighted_imitation_loss(f.pred, f.target, f.valid, weight, lt.huber_delta, lt.heading_weight);
  } else {
    f.loss = learning::imitation_loss(f.pred, f.target, f.valid, lt.huber_delta, lt.heading_weight);
  }
  if (lt.collision_weight > 0.0)
    f.loss = f.loss + lt.collision_weight * learning::collision_loss(f.pred, batch.attr, enc.mask, batch.forced, enc.state0);
  if (lt.headway_weight > 0.0)
    f.loss = f.loss + lt.headway_weight * learning::headway_loss(f.pred, batch.attr, enc.mask, batch.forced, enc.state0,
                                                       lt.headway_time_s, lt.headway_gap_m);
  if (lt.offroad_weight > 0.0)
    f.loss = f.loss + lt.offroad_weight * learning::offroad_loss(f.pred, batch.attr, enc.mask, batch.forced, enc.state0,
                                                                 batch.map_points, batch.map_mask, lt.offroad_margin_m);
  return f;
}

LossTerms loss_terms(const TrainConfig& c) {
  return {.huber_delta = c.huber_delta, .heading_weight = c.heading_weight, .moving_weight = c.moving_weight,
          .collision_weight = c.collision_weight, .follower_weight = c.follower_weight,
          .headway_weight = c.headway_weight, .headway_time_s = c.headway_time_s, .headway_gap_m = c.headway_gap_m,
          .offroad_weight = c.offroad_weight, .offroad_margin_m = c.offroad_margin_m};
}

}  // namespace

learning::EvalStats evaluate(ImapNet& net, const learning::WindowDataset& data, int batch_size, double delta, double hw) {
  torch::NoGradGuard no_grad;
  learning::PredictionMetrics metrics(data.config(), net->config().dynamics.dt_s);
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
      const learning::SceneTensors batch = data.batch(idx);
      const Forward f = forward(net, batch, data.config(), lt);
      metrics.add(batch, f.pred.narrow(-1, 0, 2), f.valid, f.loss.item<double>());
      const int current = data.config().history_steps;
      auto present = batch.valid.select(2, current);
      auto start_states = batch.states.select(2, current);
      auto pair = learning::collision_pair_mask(batch.attr, present, torch::Tensor(), start_states);
      auto hit = ((learning::circle_overlap(f.pred, batch.attr) * pair.unsqueeze(-1)).sum({2, 3}) > 0.0);  // [B, A]
      auto solid = present * (1.0 - batch.attr.select(-1, 2 + static_cast<int>(AgentType::kPedestrian)));
      colliding += (hit.to(solid.scalar_type()) * solid).sum().item<double>();
      vehicles += solid.sum().item<double>();
    }
  } catch (...) {
    net->set_attention_stats(nullptr);
    throw;
  }
  net->set_attention_stats(nullptr);
  learning::EvalStats st = metrics.result();
  st.collision_rate = vehicles > 0 ? colliding / vehicles : 0.0;
  if (attention.map_agents > 0) {
    const double n = static_cast<double>(attention.map_agents);
    st.map_entropy = attention.map_entropy / n, st.map_uniform_entropy = attention.map_uniform_entropy / n;
    st.map_top_weight = attention.map_top_weight / n, st.map_top_within_2m = attention.map_top_within_2m / n;
  }
  return st;
}

TrainResult train_imap(const TrainConfig& config, const learning::WindowDataset& train, const learning::WindowDataset& val,
                       std::ostream* log) {
  learning::check_train_inputs(config, train, val);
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
  learning::TrainHooks hooks;
  hooks.module = net.ptr().get();
  hooks.loss = [&](const learning::SceneTensors& batch) { return forward(net, batch, c.window, loss_terms(c)).loss; };
  hooks.evaluate = [&](const learning::WindowDataset& data, int batch_size) {
    return evaluate(net, data, batch_size, c.huber_delta, c.heading_weight);
  };
  hooks.save_model = [&](const fs::path& out, const std::string& rec) { save_model(out, net, c.window, rec); };
  hooks.header_json = header_json(c.model, c.window, "{}");
  hooks.check_resume = [&](const std::string& header, const std::string& where) {
    ImapConfig saved;
    learning::WindowConfig saved_window;
    parse_header_json(header, where, &saved, &saved_window, nullptr);
    if (saved.variant != c.model.variant)
      IMAPSIM_FAIL(where, ": checkpoint variant '", to_string(saved.variant), "' differs from --variant '",
                   to_string(c.model.variant), "'");
  };
  learning::TrainHistory h = learning::run_training(c, hooks, train, val, log);
  result.epochs = std::move(h.epochs);
  result.best_epoch = h.best_epoch;
  return result;
}

}  // namespace imapsim::imap
