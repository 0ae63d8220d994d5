#pragma once
// The fuzz target's body, shared by the libFuzzer binary (IMAPSIM_FUZZ=ON) and the bounded
// smoke test that CI always runs. Any exception other than imapsim::Error, any crash and any
// sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "env/core/error.h"
#include "env/io/womd_tfrecord/womd_tfrecord.h"

namespace imapsim::testing {

inline void fuzz_womd_tfrecord_one(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  // 1. The input as a whole file of records.
  try {
    auto reader = TfRecordReader::from_bytes(
        "fuzz", bytes, {.max_record_bytes = 1 << 20, .skip_corrupt = size % 2 == 1});
    std::string record;
    while (reader.next(record)) {
      (void)womd_scenario_id(record);
      try {
        (void)womd_scenario_from_proto(record, reader.where());
      } catch (const Error&) {
      }
    }
  } catch (const Error&) {
  }
  // 2. The input as one Scenario proto.
  try {
    (void)womd_scenario_id(bytes);
    (void)womd_scenario_from_proto(bytes, "fuzz");
  } catch (const Error&) {
  }
}

}  // namespace imapsim::testing
