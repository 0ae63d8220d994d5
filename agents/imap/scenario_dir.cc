#include "agents/imap/scenario_dir.h"

#include "env/core/error.h"
#if IMAPSIM_IMAP_HAVE_IO
#include "env/io/scenario_loader.h"
#endif

namespace imapsim::imap {

namespace fs = std::filesystem;

std::vector<Scenario> load_scenario_dir(const fs::path& dir, int max_files) {
  if (!fs::is_directory(dir)) IMAPSIM_FAIL(dir.string(), ": not a directory");
#if IMAPSIM_IMAP_HAVE_IO
  // The loader registry's folder format: every scene file below `dir` in path order, any
  // registered format (WOMD JSON, CommonRoad XML, ...) told apart by content.
  LoadOptions options;
  options.max_scenes = max_files;
  return load_scenarios(dir.string(), options);
#else
  IMAPSIM_FAIL(dir.string(), ": this build has no scenario loader (env/io target imapsim_io is missing)");
#endif
}

}  // namespace imapsim::imap
