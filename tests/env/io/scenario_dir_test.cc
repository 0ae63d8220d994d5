// load_scenario_dir: the training and evaluation folders are read by content, so a scene's file
// name does not decide whether it is read, and a file that is not a scene never stops a run.
#include "env/io/scenario_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "env/core/error.h"
#include "tests/env/io/womd_test_scene.h"
#include "tests/support/expect_error.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;
using testing::error_of;
using testing::small_womd_scene;
using testing::write_file;

// Whether `message` holds `part` (the message is printed when not).
::testing::AssertionResult holds(const std::string& message, const std::string& part) {
  if (message.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << message << "' lacks '" << part << "'";
}

fs::path fresh_dir(const char* name) {
  const fs::path dir = testing::temp_dir() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(ScenarioDir, FindsScenesWhateverTheirExtensionAndPassesOverOtherFiles) {
  const fs::path dir = fresh_dir("scenario_dir_mixed");
  write_file(dir / "a_scene.dat", small_womd_scene().dump());
  fs::create_directories(dir / "nested");
  write_file(dir / "nested" / "b_scene", small_womd_scene(11).dump());
  write_file(dir / "README.json", "not a scene, whatever its extension says\n");
  write_file(dir / "list.txt", "[1, 2]");
  const auto scenes = load_scenario_dir(dir);
  ASSERT_EQ(scenes.size(), 2u);  // path order: a_scene.dat, then nested/b_scene
  EXPECT_EQ(scenes[0].num_steps, 91);
  EXPECT_EQ(scenes[1].num_steps, 11);
  EXPECT_EQ(load_scenario_dir(dir, 1).size(), 1u);
}

TEST(ScenarioDir, ErrorsNameTheFolderOrTheFile) {
  const fs::path none = fresh_dir("scenario_dir_none");
  write_file(none / "notes.json", "just text");
  EXPECT_TRUE(holds(error_of([&] { load_scenario_dir(none); }), none.string() + ": a folder without scene files"));
  EXPECT_TRUE(holds(error_of([&] { load_scenario_dir(none / "missing"); }), "missing: not a directory"));
  // A file whose content is a scene format's but broken is reported, not passed over.
  const fs::path broken = fresh_dir("scenario_dir_broken");
  const fs::path bad = write_file(broken / "bad.bin", "{\"objects\": [}");
  EXPECT_TRUE(holds(error_of([&] { load_scenario_dir(broken); }), bad.string() + ": invalid JSON"));
}

}  // namespace
}  // namespace imapsim
