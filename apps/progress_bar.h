#pragma once
// A progress bar on stderr for commands that take more than a few seconds.
#include <chrono>
#include <string>

namespace imapsim::apps {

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
