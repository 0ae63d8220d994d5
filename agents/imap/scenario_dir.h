#pragma once
// Reading a directory of scenario files for training and evaluation.
#include <filesystem>
#include <vector>

#include "env/scenario.h"

namespace imapsim::imap {

// Loads every scene file below `dir` (recursively, in path order: deterministic), whatever its
// registered format (WOMD JSON, CommonRoad XML, ...; told apart by content), at most
// `max_files` scenes when > 0. Throws Error when the directory is missing, holds no scenario
// file, or the project was built without the scenario loader (env/io).
std::vector<Scenario> load_scenario_dir(const std::filesystem::path& dir, int max_files = 0);

}  // namespace imapsim::imap
