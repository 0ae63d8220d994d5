#include "agents/imap/model_io.h"

#include <gtest/gtest.h>

#include "agents/imap/rollout.h"
#include "env/core/error.h"
#include "tests/support/test_data.h"

namespace imapsim::imap {
namespace {

TEST(ModelIo, RoundTripRebuildsTheSameModel) {
  const auto dir = imapsim::testing::temp_dir();
  for (Variant v : {Variant::kNoInteract, Variant::kInteract, Variant::kMap}) {
    torch::manual_seed(5);
    ImapConfig c;
    c.variant = v;
    c.damping = 0.4;
    c.dynamics.max_accel_mps2 = 4.0;
    ImapNet net(c);
    WindowConfig w;
    w.max_agents = 12;
    const auto path = dir / (std::string(to_string(v)) + ".pt");
    save_model(path, net, w, R"({"note": "test"})");
    auto m = load_model(path);
    EXPECT_EQ(m.config.variant, v);
    EXPECT_EQ(m.config.damping, 0.4);
    EXPECT_EQ(m.config.dynamics.max_accel_mps2, 4.0);
    EXPECT_EQ(m.window.max_agents, 12);
    EXPECT_NE(m.record_json.find("test"), std::string::npos);
    auto pa = net->named_parameters(), pb = m.net->named_parameters();
    ASSERT_EQ(pa.size(), pb.size());
    for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
    // And the same outputs.
    torch::NoGradGuard g;
    torch::manual_seed(1);
    auto s = torch::randn({1, 3, 5}), attr = torch::zeros({1, 3, kAgentAttrDim});
    auto pts = torch::randn({1, 4, 3, kMapPointDim}), pm = torch::ones({1, 4, 3});
    auto h = torch::zeros({1, 3, 64}), mask = torch::ones({1, 3});
    auto a = net->step(s, attr, mask, h, net->encode_map(pts, pm));
    auto b = m.net->step(s, attr, mask, h, m.net->encode_map(pts, pm));
    EXPECT_TRUE(torch::equal(a.mu, b.mu));
  }
}

TEST(ModelIo, RejectsFilesThatAreNotModels) {
  const auto dir = imapsim::testing::temp_dir();
  const auto junk = imapsim::testing::write_file(dir / "junk.pt", "not a model");
  EXPECT_THROW(load_model(junk), Error);
  EXPECT_THROW(load_model(dir / "missing.pt"), Error);
  ImapConfig c;
  WindowConfig w;
  EXPECT_THROW(parse_header_json(R"({"format": "other"})", "x", &c, &w, nullptr), Error);
  try {
    parse_header_json(R"({"format": "imapsim-imap-v1", "variant": "map", "hidden": 64.5})", "f.pt", &c, &w, nullptr);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("hidden"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace imapsim::imap
