// `imapsim validate FILE...`: loads each data file (any registered format, see
// env/io/scenario_loader.h) and prints one summary line per scene. The first file that fails
// to load stops the command: main.cc prints the loader's message and exits with 1.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "env/io/scenario_loader.h"
#include "env/io/scenario_summary.h"

namespace imapsim::apps {

namespace {

struct ValidateOptions {
  std::vector<std::string> files;
  bool degrees = false;
  bool skip_corrupt = false;
};

int validate(const ValidateOptions& o) {
  LoadOptions load;
  load.headings_in_degrees = o.degrees;
  load.skip_corrupt = o.skip_corrupt;
  int skipped = 0;
  load.on_skipped = [&](const std::string& message) {
    std::cout << "skipped corrupt record: " << message << std::endl;
    ++skipped;
  };
  int scenes = 0;
  for (const std::string& spec : o.files) {
    for (const Scenario& s : load_scenarios(spec, load)) {
      // A folder's scenes name their own files. Flushed: a later failure keeps the line.
      std::cout << (std::filesystem::is_directory(spec) ? s.source : spec) << ": " << summarize_scenario(s) << std::endl;
      ++scenes;
    }
  }
  std::cout << "validate: " << o.files.size() << " file(s), " << scenes << " scene(s), all valid";
  if (skipped > 0) std::cout << " (" << skipped << " corrupt record(s) skipped)";
  std::cout << std::endl;
  return 0;
}

}  // namespace

Handler register_validate(CLI::App& sub) {
  auto o = std::make_shared<ValidateOptions>();
  sub.add_option("files", o->files, "Data files or folders (WOMD JSON or .json.gz, CommonRoad .xml or .xml.gz; other formats as registered)")->required();
  sub.add_flag("--skip-corrupt", o->skip_corrupt,
               "TFRecord: read past corrupt records whose length is trustworthy, and report them");
  sub.add_flag("--degrees", o->degrees, "Headings in the files are degrees (older Nocturne exports); never guessed");
  return [o] { return validate(*o); };
}

}  // namespace imapsim::apps
