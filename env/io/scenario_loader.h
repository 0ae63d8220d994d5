#pragma once
// Scene loading: files -> Scenario. The format is chosen by content, never by file name.
//
// Formats live in a small registry (kFormats in scenario_loader.cc), one line each:
//   {name, probe(path, first bytes), load_all(spec, options)}
// load_scenarios() resolves the spec to a path, reads the path's first bytes (none for a
// directory) and asks each probe in table order; the first that accepts loads the spec. Today:
//   "womd-json"      GPUDrive/Nocturne WOMD JSON export, plain or gzip (told apart by the gzip
//                    magic bytes 1f 8b), one scene per file.
//   "womd-tfrecord"  WOMD Scenario protos in a TFRecord file, FILE[:INDEX|@SCENARIO_ID]
//                    (env/io/womd_tfrecord).
//   "lyft-zarr"      Lyft Level 5 l5kit zarr directory, DIR[:SCENE] (env/io/lyft_zarr).
//   "commonroad-xml" CommonRoad 2020a scenario XML (lanelet map + recorded traffic), plain or
//                    gzip, one scene per file (env/io/commonroad/commonroad_xml.h).
//   "folder"         any other directory: every scene source found in it recursively
//                    (scene_sources), in path order, formats mixed; the last entry.
// To add a format: write its probe and load_all in its own folder under env/io/, add one line
// to kFormats, and link its target into imapsim_io. A spec may carry a selector after the path (":3", "@id"): when the
// spec itself does not exist, the part before the last ':' or '@' after the last '/' is probed.
//
// WOMD JSON semantics (parse_womd_json):
// - name (optional; defaults to the file name), scenario_id (optional), dt_s 0.1,
//   current_step 10, num_steps = length of the objects' arrays (all objects must agree; at least
//   11, so the 11-step test-split files load).
// - objects[] -> tracks: id = "id" or the object's index (duplicates are an error), type
//   (vehicle/pedestrian/cyclist/other/unset), length/width, per-step position, velocity,
//   heading, valid, goalPosition. Samples at invalid steps are not trusted (the exports write
//   -10000 or 0.0001 there): they are replaced by NaN so that any use of them shows. At valid
//   steps every number must be finite and plausible (|x|,|y| <= 1e6 m, |v| components <= 1e3
//   m/s, |heading| <= 1e4 rad); an object valid at some step needs 0 <= length, width <= 100 m
//   (0 occurs in real WOMD data) and a finite goal. A never-valid object keeps no goal.
//   JSON itself cannot hold a non-finite number: NaN/Infinity literals and literals that
//   overflow a double (1e400) are syntax errors wherever they appear, as in nlohmann-json.
// - roads[] -> RoadGraph polylines, points kept exactly as given (no resampling), id = "id" or
//   the index; an unknown road type is an error naming it.
// - tl_states {lane id: {state[], x[], y[], time_index[]}} -> one TrafficLight per key, in file
//   order: lane_id = key, state per step (kUnknown where unobserved; "stop", "go",
//   "arrow_stop", ... or WOMD's "LANE_STATE_STOP" spellings), stop point = the sample at the
//   current step (else the first).
// - metadata (optional): sdc_track_index, tracks_to_predict[].track_index, objects_of_interest.
// - Then choose_ego() (env/scenario.h): the SDC when metadata names it, else its centroid rule.
// - Unknown keys are skipped (newer exports add fields); duplicate keys are an error.
// Every problem throws imapsim::Error naming the file, the JSON path (e.g.
// "objects[3].heading[12]") and what is wrong; syntax errors also give the byte offset.
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "env/scenario.h"

namespace imapsim {

struct LoadOptions {
  // Older Nocturne exports stored headings in degrees. Explicit: the loader never guesses.
  bool headings_in_degrees = false;
  // Formats with records (TFRecord): read past a corrupt record whose length was trustworthy
  // instead of failing; each skipped record is reported through on_skipped (message names the
  // file, record index and byte offset).
  bool skip_corrupt = false;
  std::function<void(const std::string& message)> on_skipped;
  // When > 0, at most this many scenes (the first ones in order); a folder stops reading files
  // once it has them.
  int max_scenes = 0;
};

// Loads the one scene at `path` (any registered format; a spec with a selector such as
// FILE.tfrecord:INDEX works too). Throws Error when it names several scenes or is not a scene.
Scenario load_scenario(const std::filesystem::path& path, const LoadOptions& options = {});

// Loads every scene `spec` names: a path, optionally with a format's selector (see above).
std::vector<Scenario> load_scenarios(const std::string& spec, const LoadOptions& options = {});

// Parses one WOMD JSON scene held in memory; `source_name` names it in messages and becomes
// Scenario::source.
Scenario parse_womd_json(std::string_view text, const std::string& source_name,
                         const LoadOptions& options = {});

// The scene sources inside `dir`, in path order, recursively: each file whose content a format
// accepts and each directory a format accepts as a whole (a zarr dataset, not entered). Files
// that no format accepts (READMEs, lists) and names starting with '.' are passed over. Throws
// Error when `dir` is not a directory.
std::vector<std::filesystem::path> scene_sources(const std::filesystem::path& dir);

// The file's bytes, gunzipped when they start with the gzip magic (at most 1 GiB either way).
std::string read_scenario_text(const std::filesystem::path& path);

// One entry of the format registry.
struct ScenarioFormat {
  std::string_view name;
  std::string_view description;
  // True when the content looks like this format. `first_bytes` holds the file's first 4 KiB
  // ("" for a directory). Must not throw.
  bool (*probe)(const std::filesystem::path& path, std::string_view first_bytes);
  std::vector<Scenario> (*load_all)(const std::string& spec, const LoadOptions& options);
};

// The registered formats, in probe order.
std::span<const ScenarioFormat> scenario_formats();

}  // namespace imapsim
