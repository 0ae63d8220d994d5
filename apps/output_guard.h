#pragma once
// Command-line plumbing shared by the subcommands: refusing to overwrite outputs and a
// progress bar on stderr.
#include <chrono>
#include <string>

namespace imapsim::apps {

// Creates missing parent folders of `path`; throws Error when `path` exists and !force.
void check_output_path(const std::string& path, bool force);

// A one-line progress bar with ETA on stderr, drawn only when stderr is a terminal and the
// job has run for over a second (so short runs and logs stay clean).
class ProgressBar {
 public:
  ProgressBar(std::string label, int total);
  void update(int done);
  void finish();

 private:
  std::string label_;
  int total_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace imapsim::apps
