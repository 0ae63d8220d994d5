#pragma once
// Native reader for WOMD's own format: TFRecord files of waymo.open_dataset.Scenario protos
// (proto2), without TensorFlow or Python. Produces the same Scenario as the JSON loader.
//
// Spec syntax accepted by load_womd_tfrecord() (the file is recognised by content, as the
// scenario loader's registry does, not by its name):
//   FILE              every record, in file order
//   FILE:INDEX        record INDEX (from 0)
//   FILE@SCENARIO_ID  the first record whose scenario_id is SCENARIO_ID
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "env/io/womd_tfrecord/tfrecord_reader.h"
#include "env/scenario.h"

namespace imapsim {

struct WomdTfRecordOptions {
  std::uint64_t max_record_bytes = TfRecordReaderOptions{}.max_record_bytes;
  // Read past records that are corrupt but framed by a trustworthy length (bad data CRC,
  // oversized, unparsable proto, inconsistent content); they are reported, not returned.
  bool skip_corrupt = false;
};

struct TfRecordSpec {
  std::string path;
  std::optional<std::int64_t> index;       // FILE:INDEX
  std::optional<std::string> scenario_id;  // FILE@ID
};

// Splits a spec into file and selector: the spec itself when such a file exists, else the part
// before the last ':' or '@' that follows the last '/'. Throws Error on a malformed selector
// (e.g. "f.tfrecord:x").
TfRecordSpec parse_tfrecord_spec(std::string_view spec);

// Registry probe: true when `first_bytes` (the file's first bytes) start with a TFRecord header
// whose length CRC holds. Never throws.
bool probe_womd_tfrecord(const std::filesystem::path& path, std::string_view first_bytes);

// Converts one serialized Scenario proto. `source` names it in messages and becomes
// Scenario::source. Applies choose_ego(). Throws Error when the bytes do not parse or the
// content is inconsistent (track lengths, indices out of range, non-finite valid states).
Scenario womd_scenario_from_proto(std::string_view bytes, const std::string& source);

// Only the scenario_id field (5) of a serialized Scenario, without parsing the rest; nullopt
// when the bytes are not a well-formed message or carry no id.
std::optional<std::string> womd_scenario_id(std::string_view bytes);

// Loads what the spec names. Throws Error naming file, record index and byte offset on any
// corrupt record (unless skip_corrupt; then `skipped`, when given, receives what was skipped),
// and when INDEX or SCENARIO_ID does not exist.
std::vector<Scenario> load_womd_tfrecord(std::string_view spec,
                                         const WomdTfRecordOptions& options = {},
                                         std::vector<TfRecordProblem>* skipped = nullptr);

// Reads a file one record at a time (a 1 GB file never sits in memory at once).
class WomdTfRecordStream {
 public:
  explicit WomdTfRecordStream(const std::string& path, const WomdTfRecordOptions& options = {});
  // Reads the next scenario into `out`; false at the end of the file. Errors as above.
  bool next(Scenario& out);
  const std::vector<TfRecordProblem>& skipped() const { return reader_.skipped(); }
  std::uint64_t bytes_read() const { return reader_.bytes_read(); }

 private:
  TfRecordReader reader_;
  std::string buffer_;
};

}  // namespace imapsim
