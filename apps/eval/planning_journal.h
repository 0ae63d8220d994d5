#pragma once
// The episode journal of `imapsim eval planning --episodes FILE`: the full benchmark runs for
// hours, so every finished episode is appended to FILE as one JSON line (flushed at once), and
// `--resume` reads the file back and runs only the episodes it lacks. Episodes are deterministic
// in (scenario, planner, world, seed), so a resumed run prints the table an uninterrupted one
// would (the wall-clock plan times aside).
//
// Format (JSON Lines): the first line is {"imapsim_planning_journal": 1, "fingerprint": {...}},
// every further line one episode as outcome_json writes it. The fingerprint holds the options
// that decide which episodes run and how (scenarios, planners, worlds, seeds, steps, parameter
// overrides) and an FNV-1a hash of every scenario YAML and model file the episodes read, so a
// resume with other settings, edited scenarios or retrained models is refused rather than mixed.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/eval/planning_eval.h"

namespace imapsim::apps::eval {

// The run's identity as above (reads the YAMLs and hashes the model files they name).
nlohmann::json planning_fingerprint(const PlanningEvalConfig& config);

class PlanningJournal {
 public:
  // A new journal: Error when `path` exists and `force` is false. With `resume`, `path` must
  // exist and its header must equal `fingerprint`; its episodes are read (a last line cut short
  // by an interrupted write is dropped, with a warning on stderr) and new ones are appended.
  // Either way the journal is locked (flock) for as long as this object lives: a second run on
  // the same file (a resume started twice) is refused rather than interleaving its episodes.
  PlanningJournal(const std::filesystem::path& path, const nlohmann::json& fingerprint, bool resume, bool force);

  // The episodes the file held when it was opened (empty for a new journal).
  const std::vector<EpisodeOutcome>& finished() const { return finished_; }
  // Appends one episode as a line and flushes it; Error when the write fails.
  void append(const EpisodeOutcome& outcome);

 private:
  std::filesystem::path path_;
  // The locked descriptor, closed (which releases the lock) when the journal goes, also when its
  // constructor throws.
  struct FileLock {
    int fd = -1;
    FileLock() = default;
    FileLock(const FileLock&) = delete;
    FileLock& operator=(const FileLock&) = delete;
    ~FileLock();
  };
  FileLock lock_;
  std::ofstream out_;
  std::vector<EpisodeOutcome> finished_;
};

}  // namespace imapsim::apps::eval
