#include "env/io/scenario_dir.h"

#include "env/core/error.h"
#include "env/io/scenario_loader.h"

namespace imapsim {

namespace fs = std::filesystem;

std::vector<Scenario> load_scenario_dir(const fs::path& dir, int max_files) {
  if (!fs::is_directory(dir)) IMAPSIM_FAIL(dir.string(), ": not a directory");
  // The loader registry's folder format: every scene file below `dir` in path order, any
  // registered format (WOMD JSON, CommonRoad XML, ...) told apart by content.
  LoadOptions options;
  options.max_scenes = max_files;
  return load_scenarios(dir.string(), options);
}

}  // namespace imapsim
