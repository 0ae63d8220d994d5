#include "env/io/scenario_loader.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <optional>
#include <system_error>

#include "env/core/error.h"
#include "env/io/commonroad/commonroad_xml.h"
#include "env/io/gzip.h"
#include "env/io/lyft_zarr/lyft_zarr.h"
#include "env/io/womd_tfrecord/womd_tfrecord.h"

namespace imapsim {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kProbeBytes = 4096;
constexpr std::size_t kMaxFileBytes = io::kMaxDecompressedBytes;

// Up to `limit` bytes from the start of `path` (the whole file when limit is npos).
std::string read_bytes(const fs::path& path, std::size_t limit) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) IMAPSIM_FAIL(path.string(), ": cannot read: ", ec.message());
  if (limit == std::string::npos && size > kMaxFileBytes)
    IMAPSIM_FAIL(path.string(), ": file of ", size, " bytes exceeds the ", kMaxFileBytes, "-byte limit");
  std::ifstream in(path, std::ios::binary);
  if (!in) IMAPSIM_FAIL(path.string(), ": cannot open: ", std::strerror(errno));
  std::string bytes(std::min<std::uintmax_t>(size, limit), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (static_cast<std::size_t>(in.gcount()) != bytes.size()) IMAPSIM_FAIL(path.string(), ": short read");
  return bytes;
}

// The first bytes of the content: gunzipped when they start with the gzip magic. nullopt for
// gzip that does not decode: the probe that sees it claims it, so that gunzip() reports the
// corruption precisely.
std::optional<std::string> content_prefix(std::string_view first_bytes) {
  if (!io::is_gzip(first_bytes)) return std::string(first_bytes);
  std::string inflated = io::gunzip_prefix(first_bytes, 1024);
  if (inflated.empty()) return std::nullopt;
  return inflated;
}

// WOMD JSON, plain or gzip: the (decompressed) content starts with '{' after optional BOM and
// whitespace.
bool probe_womd_json(const fs::path&, std::string_view first_bytes) {
  const auto content = content_prefix(first_bytes);
  if (!content) return true;
  std::string_view text = *content;
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  const auto start = text.find_first_not_of(" \t\r\n");
  return start != std::string_view::npos && text[start] == '{';
}

// CommonRoad XML, plain or gzip (env/io/commonroad): the content opens a <commonRoad> root.
bool probe_commonroad(const fs::path&, std::string_view first_bytes) {
  const auto content = content_prefix(first_bytes);
  return content && looks_like_commonroad_xml(*content);
}

// One file, one scene: the formats without selectors.
void check_no_selector(const std::string& spec, std::string_view format) {
  if (!fs::is_regular_file(spec))
    IMAPSIM_FAIL(spec, ": a ", format, " file holds one scene and takes no selector (':INDEX' or '@ID')");
}

std::vector<Scenario> load_womd_json_all(const std::string& spec, const LoadOptions& options) {
  check_no_selector(spec, "WOMD JSON");
  std::vector<Scenario> out;
  out.push_back(parse_womd_json(read_scenario_text(spec), spec, options));
  return out;
}

std::vector<Scenario> load_commonroad_all(const std::string& spec, const LoadOptions&) {
  check_no_selector(spec, "CommonRoad XML");
  std::vector<Scenario> out;
  out.push_back(parse_commonroad_xml(read_scenario_text(spec), spec));
  return out;
}

std::string known_formats();

bool probe_folder(const fs::path& path, std::string_view) {
  std::error_code ec;
  return fs::is_directory(path, ec);
}

// Every source of the folder in path order; stops once options.max_scenes are read.
std::vector<Scenario> load_folder_all(const std::string& spec, const LoadOptions& options) {
  if (!fs::is_directory(spec)) IMAPSIM_FAIL(spec, ": a folder of scenes takes no selector (':INDEX' or '@ID')");
  const std::vector<fs::path> sources = scene_sources(spec);
  if (sources.empty()) IMAPSIM_FAIL(spec, ": a folder without scene files (known formats: ", known_formats(), ")");
  std::vector<Scenario> out;
  for (const fs::path& source : sources) {
    for (Scenario& s : load_scenarios(source.string(), options)) out.push_back(std::move(s));
    if (options.max_scenes > 0 && static_cast<int>(out.size()) >= options.max_scenes) break;
  }
  return out;
}

// Native readers (env/io/womd_tfrecord, env/io/lyft_zarr) take their own options.
std::vector<Scenario> load_womd_tfrecord_all(const std::string& spec, const LoadOptions& options) {
  WomdTfRecordOptions tf;
  tf.skip_corrupt = options.skip_corrupt;
  std::vector<TfRecordProblem> skipped;
  std::vector<Scenario> scenes = load_womd_tfrecord(spec, tf, &skipped);
  if (options.on_skipped)
    for (const auto& problem : skipped) options.on_skipped(problem.what);
  return scenes;
}
std::vector<Scenario> load_lyft_zarr_all(const std::string& spec, const LoadOptions&) {
  return load_lyft_zarr(spec);
}
// A TFRecord file starts with its first record's length; about one in 256 has '{' as the low
// byte and would pass the JSON probe. The TFRecord probe (CRC-32C over that header) decides.
bool probe_womd_json_not_tfrecord(const fs::path& path, std::string_view first_bytes) {
  return !probe_womd_tfrecord(path, first_bytes) && probe_womd_json(path, first_bytes);
}

// The registry: one line per format, probed in this order.
constexpr ScenarioFormat kFormats[] = {
    {"womd-json", "WOMD scene as GPUDrive/Nocturne JSON, plain or gzip", probe_womd_json_not_tfrecord, load_womd_json_all},
    {"womd-tfrecord", "WOMD Scenario protos in a TFRecord file, FILE[:INDEX|@SCENARIO_ID]", probe_womd_tfrecord, load_womd_tfrecord_all},
    {"lyft-zarr", "Lyft Level 5 l5kit zarr dataset directory, DIR[:SCENE]", probe_lyft_zarr, load_lyft_zarr_all},
    {"commonroad-xml", "CommonRoad 2020a scenario XML, plain or gzip", probe_commonroad, load_commonroad_all},
    // Last: a directory that no format above claims.
    {"folder", "a directory of scene files in any of these formats, mixed, read recursively", probe_folder, load_folder_all},
};

std::string known_formats() {
  std::string out;
  for (const auto& f : kFormats)
    out += (out.empty() ? "" : "; ") + std::string(f.name) + " (" + std::string(f.description) + ")";
  return out;
}

// The filesystem path a spec refers to: the spec itself, or the spec less a selector suffix.
fs::path resolve_spec(const std::string& spec) {
  std::error_code ec;
  if (fs::exists(spec, ec)) return spec;
  const auto slash = spec.find_last_of('/');
  const auto mark = spec.find_last_of(":@");
  if (mark != std::string::npos && (slash == std::string::npos || mark > slash) && mark > 0) {
    const std::string base = spec.substr(0, mark);
    if (fs::exists(base, ec)) return base;
  }
  IMAPSIM_FAIL(spec, ": no such file or directory");
}

}  // namespace

std::span<const ScenarioFormat> scenario_formats() { return kFormats; }

std::string read_scenario_text(const fs::path& path) {
  std::string bytes = read_bytes(path, std::string::npos);
  if (io::is_gzip(bytes)) return io::gunzip(bytes, path.string());
  return bytes;
}

namespace {

// The format that claims `path` (its first bytes `head`; "" for a directory), or nullptr.
const ScenarioFormat* format_of(const fs::path& path, std::string_view head, bool folders) {
  for (const auto& format : kFormats)
    if ((folders || format.load_all != load_folder_all) && format.probe(path, head)) return &format;
  return nullptr;
}

// Nested folders deeper than this are not entered (a symlink loop must not recurse forever).
constexpr int kMaxFolderDepth = 16;

void collect_sources(const fs::path& dir, int depth, std::vector<fs::path>& out) {
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(dir))
    if (!e.path().filename().string().starts_with(".")) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  for (const fs::path& p : entries) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      if (format_of(p, "", false)) out.push_back(p);
      else if (depth < kMaxFolderDepth) collect_sources(p, depth + 1, out);
    } else if (fs::is_regular_file(p, ec)) {
      const std::string head = read_bytes(p, kProbeBytes);
      if (!head.empty() && format_of(p, head, false)) out.push_back(p);
    }
  }
}

}  // namespace

std::vector<fs::path> scene_sources(const fs::path& dir) {
  if (!fs::is_directory(dir)) IMAPSIM_FAIL(dir.string(), ": not a directory");
  std::vector<fs::path> out;
  collect_sources(dir, 0, out);
  return out;
}

std::vector<Scenario> load_scenarios(const std::string& spec, const LoadOptions& options) {
  const fs::path path = resolve_spec(spec);
  std::string head;
  if (fs::is_regular_file(path)) {
    head = read_bytes(path, kProbeBytes);
    if (head.empty()) IMAPSIM_FAIL(spec, ": file is empty");
  }
  else if (!fs::is_directory(path)) IMAPSIM_FAIL(spec, ": neither a regular file nor a directory");
  const ScenarioFormat* format = format_of(path, head, true);
  if (!format) IMAPSIM_FAIL(spec, ": not a known scene format (known: ", known_formats(), ")");
  std::vector<Scenario> scenes = format->load_all(spec, options);
  if (options.max_scenes > 0 && static_cast<int>(scenes.size()) > options.max_scenes) scenes.resize(options.max_scenes);
  return scenes;
}

Scenario load_scenario(const fs::path& path, const LoadOptions& options) {
  std::vector<Scenario> scenes = load_scenarios(path.string(), options);
  if (scenes.size() != 1)
    IMAPSIM_FAIL(path.string(), ": holds ", scenes.size(), " scenes; name one with a selector (FILE:INDEX)");
  return std::move(scenes.front());
}

}  // namespace imapsim
