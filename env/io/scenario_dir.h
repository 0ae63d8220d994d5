#pragma once
// Reading a directory of scenario files for training and evaluation.
#include <filesystem>
#include <vector>

#include "env/scenario.h"

namespace imapsim {

// Loads every scene file below `dir` (recursively, in path order: deterministic), whatever its
// registered format (WOMD JSON, CommonRoad XML, ...) and whatever its name: each file is probed
// by content (scene_sources in scenario_loader.h), so a scene saved as "x.dat" is read and a
// README beside it is passed over. At most `max_files` scenes when > 0. Throws Error naming
// `dir` when it is not a directory or holds no scene file.
std::vector<Scenario> load_scenario_dir(const std::filesystem::path& dir, int max_files = 0);

}  // namespace imapsim
