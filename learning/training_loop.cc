#include "learning/training_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <sstream>

#include <nlohmann/json.hpp>

#include "env/core/error.h"
#include "learning/distributed.h"

namespace imapsim::learning {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path checkpoint_path(const fs::path& out) { return out.string() + ".ckpt"; }
fs::path csv_path(const fs::path& out) { return out.string() + ".csv"; }

namespace {

constexpr double kPi = 3.14159265358979323846;

// Linear warm-up over min(warmup_steps, total / 10) steps (short runs still decay), then cosine
// decay to final_lr_ratio * lr at the last step.
double lr_at(const TrainLoopConfig& c, long step, long total) {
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

std::vector<std::size_t> epoch_windows(const TrainLoopConfig& c, const WindowDataset& train) {
  std::vector<std::size_t> out(train.size());
  std::iota(out.begin(), out.end(), 0);
  if (c.fast_window_repeats > 1)
    for (std::size_t i = 0; i < train.size(); ++i)
      if (train.fastest_vehicle_mps(i) >= c.fast_window_speed_mps) out.insert(out.end(), c.fast_window_repeats - 1, i);
  return out;
}

void check_train_inputs(const TrainLoopConfig& c, const WindowDataset& train, const WindowDataset& val) {
  if (c.out.empty()) IMAPSIM_FAIL("train: no output path (--out)");
  if (train.size() == 0) IMAPSIM_FAIL("train: the training data holds no window with a 3 s future");
  if (val.size() == 0) IMAPSIM_FAIL("train: the validation data holds no window with a 3 s future");
  if (c.batch_size < 1 || c.epochs < 1) IMAPSIM_FAIL("train: batch size ", c.batch_size, " and epochs ", c.epochs, " must be >= 1");
  if (c.threads < 1) IMAPSIM_FAIL("train: --threads ", c.threads, " must be >= 1");
  if (!c.resume && !c.force && (fs::exists(c.out) || fs::exists(checkpoint_path(c.out))))
    IMAPSIM_FAIL(c.out.string(), ": model file already exists; pass --force to overwrite it or --resume to continue");
}

TrainHistory run_training(const TrainLoopConfig& c, const TrainHooks& hooks, const WindowDataset& train,
                          const WindowDataset& val, std::ostream* log) {
  check_train_inputs(c, train, val);
  if (!hooks.module || !hooks.loss || !hooks.evaluate || !hooks.save_model || !hooks.check_resume)
    IMAPSIM_FAIL("train: incomplete training hooks (a programming error)");
  torch::set_num_threads(c.threads);
  torch::nn::Module& net = *hooks.module;
  TrainHistory result;
  torch::optim::Adam opt(net.parameters(), torch::optim::AdamOptions(c.lr));

  if (c.fast_window_repeats < 1) IMAPSIM_FAIL("train: --fast-window-repeats ", c.fast_window_repeats, " must be >= 1");
  const std::vector<std::size_t> epoch_list = epoch_windows(c, train);
  if (c.fast_window_repeats > 1 && log && (!c.group || c.group->rank() == 0))
    *log << "train: " << (epoch_list.size() - train.size()) / (c.fast_window_repeats - 1) << " windows with a vehicle >= "
         << c.fast_window_speed_mps << " m/s, each " << c.fast_window_repeats << " times: " << epoch_list.size()
         << " windows per epoch\n";
  const long per_epoch_all = static_cast<long>((epoch_list.size() + c.batch_size - 1) / c.batch_size);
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
    std::vector<std::size_t> order = epoch_list;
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

}  // namespace imapsim::learning
