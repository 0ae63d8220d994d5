#include "apps/eval/planning_journal.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <iostream>
#include <map>
#include <sstream>

#include "env/core/data_path.h"
#include "env/core/error.h"
#include "env/env_config.h"
#include "env/state_hash.h"
#include "render/output_path.h"

namespace imapsim::apps::eval {

namespace {

constexpr const char* kJournalKey = "imapsim_planning_journal";
constexpr int kJournalVersion = 1;

// "fnv1a:<16 hex digits>" of the file's bytes, or "missing" (the episodes then fail with the
// reader's own error, which is the one to see).
std::string file_hash(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "missing";
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return "fnv1a:" + hash_hex(bytes_hash(bytes.str()));
}

// The model file a controller spec reads through `key`, resolved as ControllerParams::get_path
// does (agents/registry.cc): the YAML's folder for a written path, the working directory for
// the default.
std::filesystem::path model_path(const ControllerSpec& spec, const std::string& key, const std::string& fallback) {
  const auto it = spec.params.find(key);
  if (it == spec.params.end() || !it->second.is_string()) return resolve_data_path(fallback, {});
  return resolve_data_path(it->second.string(), spec.base_dir);
}

}  // namespace

nlohmann::json planning_fingerprint(const PlanningEvalConfig& c) {
  nlohmann::json overrides = nlohmann::json::object();
  for (const auto& [key, value] : c.ego_params) overrides[key] = value;
  std::map<std::string, std::string> files;  // path -> hash, sorted so the fingerprint is stable
  // Relative to the working directory where possible, so a moved checkout still resumes.
  auto add = [&](const std::filesystem::path& p) {
    files.emplace(std::filesystem::proximate(p).lexically_normal().string(), file_hash(p));
  };
  for (const auto& yaml : c.scenarios) {
    add(yaml);
    EnvConfig env = EnvConfig::from_file(yaml);
    ControllerSpec ego = env.agents.ego;
    for (const auto& [key, value] : c.ego_params) ego.params[key] = ParamValue::from_plain_scalar(value);
    // The planner defaults of planners/planner_controller.cc.
    add(model_path(ego, "model", "models/imap_map.pt"));
    add(model_path(ego, "sampp_model", "models/sampp_plan.pt"));
    if (env.agents.others.name == "imap") add(model_path(env.agents.others, "model", c.world_model));
  }
  add(resolve_data_path(c.world_model, {}));
  return {{"scenarios", c.scenarios},
          {"planners", c.planners},
          {"worlds", c.worlds},
          {"seeds", c.seeds},
          {"first_seed", c.first_seed},
          {"steps", c.steps},
          {"world_model", c.world_model},
          {"ego_params", overrides},
          {"adversarial_control", c.adversarial_control},
          {"success_rule", success_rule_json(c)},
          {"files", files}};
}

PlanningJournal::PlanningJournal(const std::filesystem::path& path, const nlohmann::json& fingerprint, bool resume,
                                 bool force)
    : path_(path) {
  const std::string name = path.string();
  if (!resume) {
    if (!force && std::filesystem::exists(path))
      IMAPSIM_FAIL(name, ": an episode journal already exists (--resume continues its run, --force starts over)");
    prepare_output_file(path, force);
  }
  // The lock comes before anything is truncated or read. (POSIX flock rather than a library: the
  // standard library has no file locks, and the lock ends with the process however it ends.)
  lock_.fd = ::open(name.c_str(), (resume ? O_RDONLY : O_RDWR | O_CREAT) | O_CLOEXEC, 0644);
  if (lock_.fd < 0)
    IMAPSIM_FAIL(name, resume ? ": --resume needs the episode journal of an earlier run, and it cannot be read"
                              : ": cannot create the episode journal");
  if (::flock(lock_.fd, LOCK_EX | LOCK_NB) != 0)
    IMAPSIM_FAIL(name, ": another imapsim run is writing this episode journal (it holds the file's lock)");
  if (!resume) {
    out_.open(path, std::ios::trunc);
    out_ << nlohmann::json{{kJournalKey, kJournalVersion}, {"fingerprint", fingerprint}}.dump() << "\n" << std::flush;
    if (!out_) IMAPSIM_FAIL(name, ": cannot write the episode journal");
    return;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) IMAPSIM_FAIL(name, ": --resume needs the episode journal of an earlier run, and it cannot be read");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  // An interrupted write leaves a last line without its newline: that episode did not finish.
  const bool cut_short = !text.empty() && text.back() != '\n';
  std::size_t keep_bytes = text.size();
  if (cut_short) {
    keep_bytes -= lines.back().size();
    std::cerr << name << ": dropping the unfinished last line (an interrupted write); its episode runs again\n";
    lines.pop_back();
  }
  if (lines.empty()) IMAPSIM_FAIL(name, ": empty, not an episode journal (it starts with a header line)");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(lines[0]);
  } catch (const nlohmann::json::exception& e) {
    IMAPSIM_FAIL(name, ":1: not an episode journal header (", e.what(), ")");
  }
  if (!header.is_object() || !header.contains(kJournalKey) || !header.contains("fingerprint"))
    IMAPSIM_FAIL(name, ":1: not an episode journal header (no '", kJournalKey, "' and 'fingerprint')");
  if (header[kJournalKey] != kJournalVersion)
    IMAPSIM_FAIL(name, ":1: journal version ", header[kJournalKey].dump(), ", this build reads ", kJournalVersion);
  if (header["fingerprint"] != fingerprint) {
    std::string differ;
    const auto& old = header["fingerprint"];
    for (const auto& [key, value] : fingerprint.items())
      if (!old.contains(key) || old[key] != value) differ += (differ.empty() ? "" : ", ") + key;
    IMAPSIM_FAIL(name, ": written by a run with other settings or files (", differ.empty() ? "extra keys" : differ,
                 " differ); --resume continues only the same run (start a new journal, or --force to overwrite)");
  }
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const std::string where = name + ":" + std::to_string(k + 1);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(lines[k]);
    } catch (const nlohmann::json::exception& e) {
      IMAPSIM_FAIL(where, ": not JSON (", e.what(), ")");
    }
    finished_.push_back(outcome_from_json(j, where));
  }
  // Append after the last complete line, so a dropped partial line does not precede new ones.
  if (cut_short) std::filesystem::resize_file(path, keep_bytes);
  out_.open(path, std::ios::app);
  if (!out_) IMAPSIM_FAIL(name, ": cannot append to the episode journal");
}

PlanningJournal::FileLock::~FileLock() {
  if (fd >= 0) ::close(fd);
}

void PlanningJournal::append(const EpisodeOutcome& outcome) {
  out_ << outcome_json(outcome).dump() << "\n" << std::flush;
  if (!out_) IMAPSIM_FAIL(path_.string(), ": cannot append episode ", outcome.index, " to the journal");
}

}  // namespace imapsim::apps::eval
