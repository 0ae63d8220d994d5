#include "apps/eval/predictors.h"

#include "agents/imap/model_io.h"
#include "agents/imap/rollout.h"
#include "learning/torch_unicycle.h"
#include "env/core/error.h"
#include "agents/sampp/sampp.h"

namespace imapsim::eval {

namespace {

class ConstantVelocity final : public Predictor {
 public:
  explicit ConstantVelocity(double dt) : dt_(dt) {}
  torch::Tensor predict(const learning::SceneTensors& scene, int current, int horizon) override {
    return learning::constant_velocity_rollout(scene.states.select(2, current), horizon, dt_).narrow(-1, learning::kX, 2);
  }

 private:
  double dt_;
};

class ImapRollout final : public Predictor {
 public:
  explicit ImapRollout(const std::filesystem::path& file) : model_(imap::load_model(file)) {
    model_.net->eval();
  }
  torch::Tensor predict(const learning::SceneTensors& scene, int current, int horizon) override {
    torch::InferenceMode guard;
    auto enc = imap::encode_history(model_.net, scene, current, model_.window.history_steps);
    imap::RolloutOptions o;
    o.horizon = horizon;
    auto r = imap::rollout(model_.net, enc, o);
    return r.states.narrow(-1, learning::kX, 2);
  }
  bool uses_map() const override { return model_.config.variant == imap::Variant::kMap; }
  learning::MapSelection map_selection() const override { return model_.window.map_selection; }

 private:
  imap::LoadedModel model_;
};

class SamppDecoder final : public Predictor {
 public:
  explicit SamppDecoder(const std::filesystem::path& file) : model_(sampp::load_sampp(file)) {
    model_.net->eval();
  }
  torch::Tensor predict(const learning::SceneTensors& scene, int current, int horizon) override {
    torch::InferenceMode guard;
    auto p = sampp::predict_positions(model_.net, scene, current);
    IMAPSIM_CHECK(p.size(2) >= horizon, "SAMPP model predicts ", p.size(2), " steps, the table needs ", horizon);
    return p.narrow(2, 0, horizon);
  }

 private:
  sampp::LoadedSampp model_;
};

}  // namespace

std::unique_ptr<Predictor> make_constant_velocity_predictor(double dt_s) {
  return std::make_unique<ConstantVelocity>(dt_s);
}

std::unique_ptr<Predictor> make_imap_predictor(const std::filesystem::path& model_file) {
  return std::make_unique<ImapRollout>(model_file);
}

std::unique_ptr<Predictor> make_sampp_predictor(const std::filesystem::path& model_file) {
  return std::make_unique<SamppDecoder>(model_file);
}

const std::vector<RowSpec>& table_rows() {
  static const std::vector<RowSpec> rows = {
      {"cv", "Const. velocity", ""},
      {"sampp", "SAMPP*", "sampp.pt"},
      {"sampp_plan", "SAMPP*(plan)", "sampp_plan.pt", true},
      {"no_interact", "No Interact.", "imap_no_interact.pt"},
      {"interact", "+Interact.", "imap_interact.pt"},
      {"map", "+Map", "imap_map.pt"},
      {"map_nlls", "+NLLS", "imap_map_nlls.pt"},
  };
  return rows;
}

}  // namespace imapsim::eval
