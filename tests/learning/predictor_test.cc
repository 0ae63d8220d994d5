#include "learning/predictor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "env/core/error.h"
#include "learning/baseline_predictors.h"

namespace imapsim::learning {
namespace {

// Two scenes of three agents over 6 steps: agent a of scene b drives along x at (b + 1) (a + 1)
// m/s from x = 10 a; agent 2 of scene 1 is absent at the current step (2).
PredictionScene two_scenes() {
  const long b = 2, a = 3, t = 6;
  PredictionScene ps;
  ps.scene.states = torch::zeros({b, a, t, 5});
  ps.scene.valid = torch::ones({b, a, t});
  for (long i = 0; i < b; ++i)
    for (long j = 0; j < a; ++j)
      for (long k = 0; k < t; ++k) {
        const float v = static_cast<float>((i + 1) * (j + 1));
        ps.scene.states[i][j][k] = torch::tensor({10.0f * j + 0.1f * v * k, 0.0f, 1.0f, 0.0f, v});
      }
  ps.scene.valid[1][2][2] = 0.0f;
  ps.scene.attr = torch::zeros({b, a, kAgentAttrDim});
  ps.current = 2;
  ps.ego_index = 0;
  return ps;
}

TEST(Predictor, TheRegistryBuildsTheRuleBasedOnesAndNamesTheKnownOnes) {
  const auto names = predictor_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "constant_velocity"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "log_replay"), names.end());
  EXPECT_EQ(make_predictor("constant_velocity")->name(), "constant_velocity");
  EXPECT_FALSE(make_predictor("log_replay")->reactive());
  try {
    make_predictor("telepathy");
    FAIL() << "an unknown predictor was built";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("telepathy"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("log_replay"), std::string::npos) << "the known names are listed";
  }
  // Registering a name again keeps the first factory.
  register_predictor("log_replay", [](const PredictorOptions&) -> std::shared_ptr<Predictor> {
    return std::make_shared<ConstantVelocityPredictor>();
  });
  EXPECT_EQ(make_predictor("log_replay")->name(), "log_replay");
}

TEST(Predictor, RuleBasedPredictAllCoversEveryAgentOfEveryScene) {
  const auto ps = two_scenes();
  auto cv = make_predictor("constant_velocity", {.model_file = {}, .dt_s = 0.1});
  cv->prepare(ps, 3);
  const auto all = cv->predict_all();
  ASSERT_EQ(all.states.sizes(), (std::vector<long>{2, 3, 3, 5}));
  // Scene 1, agent 1: 4 m/s from x = 10 + 0.8 at step 2.
  EXPECT_NEAR(all.states[1][1][2][0].item<float>(), 10.8 + 0.4 * 3, 1e-5);
  EXPECT_EQ(all.mask[0][0].sum().item<float>(), 3.0f);  // the ego is predicted too
  EXPECT_EQ(all.mask[1][2].sum().item<float>(), 0.0f);  // absent now: not predicted
  // The log replay of the same scenes is the recording.
  auto log = make_predictor("log_replay");
  log->prepare(ps, 3);
  const auto replay = log->predict_all();
  EXPECT_TRUE(torch::equal(replay.states, ps.scene.states.narrow(2, 3, 3)));
  EXPECT_TRUE(torch::allclose(replay.states, all.states, 1e-5, 1e-5)) << "constant speed: CV is the log";
  // Planning needs one scene.
  EXPECT_THROW(cv->predict(torch::zeros({4, 3, 5})), ContractError);
  auto one = ps;
  one.scene.states = ps.scene.states.narrow(0, 0, 1);
  one.scene.valid = ps.scene.valid.narrow(0, 0, 1);
  cv->prepare(one, 3);
  const auto p = cv->predict(torch::zeros({4, 3, 5}));
  EXPECT_EQ(p.states.size(0), 1);
  EXPECT_EQ(p.mask[0][0].sum().item<float>(), 0.0f);  // the ego's row is the plan's, not predicted
  EXPECT_EQ(p.mask[0][1].sum().item<float>(), 3.0f);
  EXPECT_EQ(cv->calls(), 1);
}

}  // namespace
}  // namespace imapsim::learning
