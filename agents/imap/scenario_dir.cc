#include "agents/imap/scenario_dir.h"

#include <algorithm>

#include "env/core/error.h"
#if IMAPSIM_IMAP_HAVE_IO
#include "env/io/scenario_loader.h"
#endif

namespace imapsim::imap {

namespace fs = std::filesystem;

std::vector<Scenario> load_scenario_dir(const fs::path& dir, int max_files) {
  if (!fs::is_directory(dir)) IMAPSIM_FAIL(dir.string(), ": not a directory");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    auto ends = [&](const std::string& s) { return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0; };
    if (e.is_regular_file() && (ends(".json") || ends(".json.gz"))) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) IMAPSIM_FAIL(dir.string(), ": no .json or .json.gz scenario files");
  if (max_files > 0 && static_cast<int>(files.size()) > max_files) files.resize(max_files);
#if IMAPSIM_IMAP_HAVE_IO
  std::vector<Scenario> out;
  out.reserve(files.size());
  for (const auto& f : files) out.push_back(load_scenario(f));
  return out;
#else
  IMAPSIM_FAIL(dir.string(), ": this build has no scenario loader (env/io target imapsim_io is missing)");
#endif
}

}  // namespace imapsim::imap
