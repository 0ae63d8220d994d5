#include "agents/sampp/sampp_trainer.h"

#include <nlohmann/json.hpp>

#include "agents/sampp/sampp.h"
#include "env/core/error.h"

namespace imapsim::sampp {

namespace fs = std::filesystem;
using nlohmann::json;

torch::Tensor target_mask(const SamppConfig& c, const learning::SceneTensors& batch, int current) {
  auto m = batch.valid.narrow(2, current + 1, c.horizon) * batch.valid.select(2, current).unsqueeze(-1);
  if (c.variant == SamppVariant::kPlan) {
    m = m.clone();
    m.select(1, 0).zero_();  // the ego's future is an input, not a target
  }
  return m;
}

torch::Tensor position_loss(const torch::Tensor& pred, const torch::Tensor& target, const torch::Tensor& mask,
                            double delta) {
  // Masking the difference (not the value) keeps zero-filled invalid targets out of the loss
  // and its gradient.
  auto d = pred - target.narrow(-1, 0, 2);
  auto ad = d.abs();
  auto per = torch::where(ad < delta, 0.5 * d * d, delta * (ad - 0.5 * delta)).sum(-1);
  auto masked = torch::where(mask > 0.5, per, torch::zeros_like(per));
  return masked.sum() / mask.sum().clamp_min(1.0);
}

namespace {
struct Forward {
  torch::Tensor pred, mask, loss;
};

Forward forward(SamppNet& net, const learning::SceneTensors& batch, int current, double delta) {
  Forward f;
  f.pred = forward_scene(net, batch, current);
  f.mask = target_mask(net->config(), batch, current);
  f.loss = position_loss(f.pred, batch.states.narrow(2, current + 1, net->config().horizon), f.mask, delta);
  return f;
}

void check_fits(const SamppConfig& m, const learning::WindowConfig& w, const std::string& where) {
  if (m.horizon != w.horizon || m.history_steps != w.history_steps)
    IMAPSIM_FAIL(where, ": SAMPP horizon/history ", m.horizon, "/", m.history_steps, " differ from the windows' ",
                 w.horizon, "/", w.history_steps);
}
}  // namespace

learning::EvalStats evaluate_sampp(SamppNet& net, const learning::WindowDataset& data, int batch_size, double delta) {
  torch::NoGradGuard no_grad;
  check_fits(net->config(), data.config(), "evaluate");
  const int current = data.config().history_steps;
  learning::PredictionMetrics metrics(data.config(), net->config().dt_s);
  std::vector<std::size_t> idx;
  for (std::size_t start = 0; start < data.size(); start += static_cast<std::size_t>(batch_size)) {
    idx.clear();
    for (std::size_t i = start; i < std::min(data.size(), start + batch_size); ++i) idx.push_back(i);
    const learning::SceneTensors batch = data.batch(idx);
    const Forward f = forward(net, batch, current, delta);
    metrics.add(batch, f.pred, f.mask, f.loss.item<double>());
  }
  return metrics.result();
}

SamppTrainResult train_sampp(const SamppTrainConfig& config, const learning::WindowDataset& train,
                             const learning::WindowDataset& val, std::ostream* log) {
  const learning::TrainLoopConfig& c = config.train;
  learning::check_train_inputs(c, train, val);
  check_fits(config.model, c.window, "train");
  check_fits(config.model, train.config(), "train data");
  check_fits(config.model, val.config(), "validation data");
  torch::set_num_threads(c.threads);
  // Parameters come from LibTorch's global generator: seed it right before building.
  torch::manual_seed(c.seed);
  SamppTrainResult result;
  result.net = SamppNet(config.model);
  SamppNet& net = result.net;
  const int current = c.window.history_steps;
  learning::TrainHooks hooks;
  hooks.module = net.ptr().get();
  hooks.loss = [&](const learning::SceneTensors& batch) { return forward(net, batch, current, c.huber_delta).loss; };
  hooks.evaluate = [&](const learning::WindowDataset& data, int batch_size) {
    return evaluate_sampp(net, data, batch_size, c.huber_delta);
  };
  hooks.save_model = [&](const fs::path& out, const std::string& rec) { save_sampp(out, net, c.window, rec); };
  hooks.header_json = sampp_header_json(config.model, c.window, "{}");
  hooks.check_resume = [&](const std::string& header, const std::string& where) {
    SamppConfig saved;
    learning::WindowConfig saved_window;
    parse_sampp_header(header, where, &saved, &saved_window, nullptr);
    if (saved.variant != config.model.variant)
      IMAPSIM_FAIL(where, ": checkpoint model '", to_string(saved.variant), "' differs from --model '",
                   to_string(config.model.variant), "'");
    if (saved.hidden != config.model.hidden || saved.embed != config.model.embed || saved.heads != config.model.heads)
      IMAPSIM_FAIL(where, ": checkpoint sizes (embed ", saved.embed, ", hidden ", saved.hidden, ", heads ",
                   saved.heads, ") differ from this run's");
  };
  auto h = learning::run_training(c, hooks, train, val, log);
  result.epochs = std::move(h.epochs);
  result.best_epoch = h.best_epoch;
  return result;
}

}  // namespace imapsim::sampp
