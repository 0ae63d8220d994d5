#include "agents/log_replay.h"

#include <gtest/gtest.h>

#include <vector>

#include "env/core/error.h"
#include "tests/agents/test_world.h"

namespace imapsim {
namespace {

TEST(LogReplay, IsReplayedByTheEnvAndNeverActs) {
  testing::TestWorld w;
  w.add_agent({0, 0}, 0.0, 5.0);
  LogReplayController c;
  EXPECT_EQ(c.name(), "log_replay");
  const std::vector<int> agents{0};
  c.reset(w.view(), agents, 1);
  std::vector<Action> out(1);
  EXPECT_THROW(c.act(w.view(), agents, out), ContractError);
}

}  // namespace
}  // namespace imapsim
