#include "agents/registry.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "agents/constant_velocity.h"
#include "agents/idm.h"
#include "env/core/error.h"

namespace imapsim {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Registry, KnowsTheBuiltInsSorted) {
  const auto names = known_controllers();
  for (const char* n : {"constant_velocity", "idm", "log_replay"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    EXPECT_TRUE(is_known_controller(n));
  }
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  EXPECT_FALSE(is_known_controller("idmm"));
}

TEST(Registry, BuildsEachBuiltInByName) {
  EXPECT_EQ(make_controller("log_replay")->name(), "log_replay");
  EXPECT_EQ(make_controller("constant_velocity")->name(), "constant_velocity");
  EXPECT_EQ(make_controller("idm")->name(), "idm");
}

TEST(Registry, UnknownNameListsKnownOnes) {
  const std::string msg = error_of([] { make_controller("idmm"); });
  EXPECT_NE(msg.find("'idmm'"), std::string::npos) << msg;
  for (const char* n : {"constant_velocity", "idm", "log_replay"})
    EXPECT_NE(msg.find(n), std::string::npos) << msg;
}

TEST(Registry, UnknownParameterListsUnknownAndKnownKeys) {
  ControllerParams p;
  p.set("time_headway", 1.0).set("min_gap_m", 3.0);  // typo of time_headway_s
  const std::string msg = error_of([&] { make_controller("idm", p); });
  EXPECT_NE(msg.find("'idm'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown parameter(s) time_headway;"), std::string::npos) << msg;
  EXPECT_NE(msg.find("time_headway_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("desired_speed_mps"), std::string::npos) << msg;

  ControllerParams none_known;
  none_known.set_option("model", "x.pt");
  const std::string msg2 = error_of([&] { make_controller("log_replay", none_known); });
  EXPECT_NE(msg2.find("model"), std::string::npos) << msg2;
  EXPECT_NE(msg2.find("(none)"), std::string::npos) << msg2;
}

TEST(Registry, ParametersReachTheController) {
  ControllerParams p;
  p.set("time_headway_s", 1.2).set("desired_speed_mps", 9.0).set("lane_heading_tolerance_deg", 30);
  auto c = make_controller("idm", p);
  const auto* idm = dynamic_cast<const IdmController*>(c.get());
  ASSERT_NE(idm, nullptr);
  EXPECT_EQ(idm->config().time_headway_s, 1.2);
  EXPECT_EQ(idm->config().desired_speed_mps.value(), 9.0);
  EXPECT_NEAR(idm->config().lane_heading_tolerance_rad, 30 * 3.14159265358979 / 180, 1e-9);
  EXPECT_EQ(idm->config().min_gap_m, 2.0);  // default kept

  ControllerParams cv;
  cv.set("yaw_rate_from_history", 1);
  auto c2 = make_controller("constant_velocity", cv);
  EXPECT_TRUE(dynamic_cast<const ConstantVelocityController&>(*c2).yaw_rate_from_history());
}

TEST(Registry, SameParamsTwiceStillChecked) {
  // Keys read by one build must not count as used for the next one.
  ControllerParams p;
  p.set("time_headway_s", 1.2);
  EXPECT_NO_THROW(make_controller("idm", p));
  EXPECT_THROW(make_controller("constant_velocity", p), Error);
}

TEST(Registry, BadValuesAreErrorsNamingTheKey) {
  ControllerParams as_string;
  as_string.set_option("time_headway_s", "fast");
  EXPECT_NE(error_of([&] { make_controller("idm", as_string); }).find("time_headway_s"),
            std::string::npos);
  ControllerParams negative;
  negative.set("max_accel_mps2", -1);
  EXPECT_NE(error_of([&] { make_controller("idm", negative); }).find("max_accel_mps2"),
            std::string::npos);
  ControllerParams not_bool;
  not_bool.set("yaw_rate_from_history", 0.5);
  EXPECT_NE(error_of([&] { make_controller("constant_velocity", not_bool); })
                .find("yaw_rate_from_history"),
            std::string::npos);
}

TEST(ControllerParams, TypedGetters) {
  ControllerParams p;
  p.set("n", 3).set("x", 3.5).set_option("mode", "fast");
  EXPECT_EQ(p.get_int("n", 0), 3);
  EXPECT_THROW(p.get_int("x", 0), Error);
  EXPECT_EQ(p.get("missing", 7.5), 7.5);
  EXPECT_EQ(p.get_option("mode", ""), "fast");
  EXPECT_THROW(p.get_option("n", ""), Error);
  EXPECT_THROW(p.get("mode", 0), Error);
  EXPECT_NO_THROW(p.check_all_used("test"));
  p.set("unused", 1);
  EXPECT_THROW(p.check_all_used("test"), Error);
  ControllerParams words;
  words.set_option("on", "true").set_option("off", "false").set_option("bad", "yes please");
  EXPECT_TRUE(words.get_bool("on", false));
  EXPECT_FALSE(words.get_bool("off", true));
  EXPECT_THROW(words.get_bool("bad", false), Error);
  ControllerParams inf;
  inf.set("v", std::numeric_limits<double>::infinity());
  EXPECT_THROW(inf.get("v", 0), Error);
}

class NamedController final : public Controller {
 public:
  explicit NamedController(double gain) : gain_(gain) {}
  std::string name() const override { return "test_gain"; }
  void reset(const WorldView&, std::span<const int>, std::uint64_t) override {}
  void act(const WorldView&, std::span<const int>, std::span<Action> out) override {
    for (Action& a : out) a = Action{gain_, 0.0};
  }

 private:
  double gain_;
};

TEST(Registry, LaterLibrariesRegisterExplicitly) {
  register_controller("test_gain", [](const ControllerParams& p) {
    return std::make_unique<NamedController>(p.get("gain", 1.0));
  });
  EXPECT_TRUE(is_known_controller("test_gain"));
  ControllerParams p;
  p.set("gain", 2.0);
  EXPECT_EQ(make_controller("test_gain", p)->name(), "test_gain");
  EXPECT_THROW(register_controller("test_gain", [](const ControllerParams&) {
                 return std::unique_ptr<Controller>(new NamedController(0));
               }),
               Error);
  EXPECT_THROW(register_controller("", [](const ControllerParams&) {
                 return std::unique_ptr<Controller>(new NamedController(0));
               }),
               Error);
  EXPECT_THROW(register_controller("idm", nullptr), Error);
}

}  // namespace
}  // namespace imapsim
