#include "agents/imap/model_io.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "learning/model_file.h"
#include "agents/imap/rollout.h"
#include "env/core/error.h"
#include "tests/support/test_data.h"

namespace imapsim::imap {
using namespace learning;  // the window, tensor and loss helpers the IMAP code is built on
namespace {

TEST(ModelIo, RoundTripRebuildsTheSameModel) {
  const auto dir = imapsim::testing::temp_dir();
  for (bool local : {false, true})
  for (Variant v : {Variant::kNoInteract, Variant::kInteract, Variant::kMap}) {
    torch::manual_seed(5);
    ImapConfig c;
    c.variant = v;
    c.local = local;
    c.map_prior_m = 6.5;
    c.damping = 0.4;
    c.dynamics.max_accel_mps2 = 4.0;
    ImapNet net(c);
    WindowConfig w;
    w.max_agents = 12;
    w.map_selection = local ? MapSelection::kAgents : MapSelection::kCentre;
    const auto path = dir / (std::string(to_string(v)) + (local ? "_local" : "") + ".pt");
    save_model(path, net, w, R"({"note": "test"})");
    auto m = load_model(path);
    EXPECT_EQ(m.config.variant, v);
    EXPECT_EQ(m.config.local, local);
    EXPECT_EQ(m.config.map_prior_m, local ? 6.5 : ImapConfig{}.map_prior_m);
    EXPECT_EQ(m.window.map_selection, w.map_selection);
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

// Model files written before the local architecture have no "architecture" and no
// "window.map_selection": they are the paper's letter with the ego-centred map. Unknown values
// are errors naming the field.
TEST(ModelIo, HeadersWithoutTheArchitectureAreThePapersAndBadValuesAreErrors) {
  ImapConfig c;
  WindowConfig w;
  auto header = nlohmann::json::parse(header_json(c, w, "{}"));
  ASSERT_TRUE(header.contains("architecture"));
  header.erase("architecture");
  header["window"].erase("map_selection");
  ImapConfig got;
  got.local = true;
  WindowConfig got_w;
  got_w.map_selection = MapSelection::kAgents;
  parse_header_json(header.dump(), "old.pt", &got, &got_w, nullptr);
  EXPECT_FALSE(got.local);
  EXPECT_EQ(got_w.map_selection, MapSelection::kCentre);
  auto bad = header;
  bad["architecture"] = "quantum";
  EXPECT_THROW(
      {
        try {
          parse_header_json(bad.dump(), "bad.pt", &got, &got_w, nullptr);
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("bad.pt: model header 'architecture' is 'quantum'"), std::string::npos)
              << e.what();
          throw;
        }
      },
      Error);
  auto bad_w = header;
  bad_w["window"]["map_selection"] = "everywhere";
  EXPECT_THROW(parse_header_json(bad_w.dump(), "bad.pt", &got, &got_w, nullptr), Error);
  auto local = header;
  local["architecture"] = "local";  // a local header must carry its priors
  EXPECT_THROW(parse_header_json(local.dump(), "bad.pt", &got, &got_w, nullptr), Error);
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

// The models shipped in models/ (written before the header code moved to model_file.cc) load,
// and their steps run; the SAMPP files carry the shared layout with their own format tag.
TEST(ModelIo, ShippedModelsStillLoad) {
  const auto dir = imapsim::testing::source_dir() / "models";
  for (const auto& [file, variant] : {std::pair{"imap_no_interact.pt", Variant::kNoInteract},
                                      std::pair{"imap_interact.pt", Variant::kInteract},
                                      std::pair{"imap_map.pt", Variant::kMap}, std::pair{"imap_map_nlls.pt", Variant::kMap}}) {
    SCOPED_TRACE(file);
    const auto m = load_model(dir / file);
    EXPECT_EQ(m.config.variant, variant);
    EXPECT_NE(m.record_json, "{}");
    auto net = m.net;
    torch::NoGradGuard g;
    const long a = 3;
    auto s = torch::zeros({1, a, 5}), attr = torch::zeros({1, a, kAgentAttrDim});
    s.select(-1, 2).fill_(1.0), s.select(-1, 4).fill_(5.0);
    const auto out = net->step(s, attr, torch::ones({1, a}), net->zero_hidden(1, a),
                               net->encode_map(torch::zeros({1, 2, 3, kMapPointDim}), torch::ones({1, 2, 3})));
    EXPECT_TRUE(torch::isfinite(out.mu).all().item<bool>());
  }
  for (const char* file : {"sampp.pt", "sampp_plan.pt"}) {
    SCOPED_TRACE(file);
    torch::serialize::InputArchive ar;
    const ModelHeaderReader h(read_model_file(dir / file, ar, "a SAMPP"), file);
    EXPECT_NO_THROW(h.need_format("imapsim-sampp-v1"));
    WindowConfig w;
    EXPECT_NO_THROW(h.window(&w));
    // An IMAP loader refuses it, naming the format.
    try {
      load_model(dir / file);
      ADD_FAILURE() << "loaded a SAMPP file as IMAP";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("imapsim-sampp-v1"), std::string::npos) << e.what();
    }
  }
}

// A header whose sizes disagree with the stored parameters fails at load, naming the file.
TEST(ModelIo, HeaderSizesThatDoNotMatchTheParametersAreRejected) {
  const auto dir = imapsim::testing::temp_dir();
  ImapConfig c;
  c.variant = Variant::kInteract;
  ImapNet net(c);
  ImapConfig wrong = c;
  wrong.gnn_width = 16;
  const auto path = dir / "mismatch.pt";
  save_model_file(path, *net, header_json(wrong, WindowConfig{}, "{}"));
  try {
    load_model(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mismatch.pt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("parameters do not match"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace imapsim::imap
