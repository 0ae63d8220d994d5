#pragma once
// TFRecord framing: each record is
//   uint64 length (little-endian) | uint32 masked CRC-32C of the 8 length bytes |
//   data[length] | uint32 masked CRC-32C of the data.
// The reader streams: it holds one record in memory, never the whole file.
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace imapsim {

struct TfRecordReaderOptions {
  // Records longer than this are refused before anything is allocated for them. Real WOMD
  // Scenario records are a few MB; 256 MiB leaves room and bounds what a corrupt file can cost.
  std::uint64_t max_record_bytes = 256ull << 20;
  // Read past a record whose length was trustworthy (its CRC held) but whose data is bad (data
  // CRC mismatch, oversized, or unusable to the caller), reporting it in skipped().
  bool skip_corrupt = false;
};

// A record that was skipped under skip_corrupt.
struct TfRecordProblem {
  std::int64_t index = -1;   // record index in the file, from 0
  std::uint64_t offset = 0;  // byte offset of the record's length field
  std::string what;          // full message, naming the file, index and offset
};

class TfRecordReader {
 public:
  // Opens `path`; throws Error when it cannot be opened.
  explicit TfRecordReader(const std::string& path, TfRecordReaderOptions options = {});
  // Reads from memory (tests and fuzzing); `name` stands for the file in messages.
  static TfRecordReader from_bytes(std::string name, std::string bytes,
                                   TfRecordReaderOptions options = {});
  ~TfRecordReader();
  TfRecordReader(TfRecordReader&&) noexcept;
  TfRecordReader& operator=(TfRecordReader&&) noexcept;

  // Reads the next record's data into `data` (its buffer is reused); false at a clean end of
  // file. Throws Error naming the file, record index and byte offset on a truncated record, a
  // length or data CRC mismatch or an oversized length (the last two skipped and reported
  // instead under skip_corrupt; a bad length CRC cannot be skipped: nothing after it can be
  // trusted).
  bool next(std::string& data);
  // Moves past the next record without reading or checking its data (its length CRC is still
  // checked); false at end of file. Used to reach FILE:INDEX without parsing earlier records.
  bool skip();

  // Index and byte offset of the record last returned by next()/skip().
  std::int64_t index() const { return index_; }
  std::uint64_t offset() const { return offset_; }
  // "FILE record INDEX at byte OFFSET", for messages about the record last returned.
  std::string where() const;
  // Reports a caller-side problem with the last record (e.g. its proto does not parse): under
  // skip_corrupt it is recorded in skipped(), otherwise Error(what) is thrown.
  void reject_last(const std::string& what);
  const std::vector<TfRecordProblem>& skipped() const { return skipped_; }
  const std::string& name() const { return name_; }
  // Bytes consumed so far (framing included).
  std::uint64_t bytes_read() const { return next_offset_; }

 private:
  TfRecordReader() = default;
  enum class Header { kEnd, kOk, kSkipped };
  Header read_header(std::uint64_t& length);
  [[noreturn]] void fail(std::uint64_t offset, const std::string& what) const;
  void record_problem(std::uint64_t offset, const std::string& what);
  bool seek_past(std::uint64_t length);

  std::string name_;
  TfRecordReaderOptions options_;
  std::unique_ptr<std::istream> in_;
  std::uint64_t size_ = 0;         // total bytes in the source
  std::uint64_t next_offset_ = 0;  // offset of the next record's length field
  std::int64_t next_index_ = 0;
  std::int64_t index_ = -1;
  std::uint64_t offset_ = 0;
  std::vector<TfRecordProblem> skipped_;
};

// Frames `data` as one TFRecord record (for writers, tests and the fuzz corpus).
std::string frame_tfrecord(std::string_view data);

}  // namespace imapsim
