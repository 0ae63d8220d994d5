#include "env/io/womd_tfrecord/tfrecord_reader.h"

#include <gtest/gtest.h>

#include <string>

#include "env/core/error.h"
#include "env/io/womd_tfrecord/crc32c.h"

namespace imapsim {
namespace {

std::string three_records() {
  return frame_tfrecord("alpha") + frame_tfrecord("") + frame_tfrecord(std::string(300, 'z'));
}

// Runs `f`, expecting an Error whose message contains every one of `parts`.
template <typename F>
void expect_error(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    FAIL() << "no Error thrown";
  } catch (const Error& e) {
    for (const auto& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

TEST(TfRecordReader, FramesAndReadsRecords) {
  const std::string framed = frame_tfrecord("alpha");
  ASSERT_EQ(framed.size(), 8u + 4u + 5u + 4u);
  EXPECT_EQ(framed[0], 5);  // little-endian length
  auto r = TfRecordReader::from_bytes("mem", three_records());
  std::string data;
  ASSERT_TRUE(r.next(data));
  EXPECT_EQ(data, "alpha");
  EXPECT_EQ(r.index(), 0);
  EXPECT_EQ(r.offset(), 0u);
  ASSERT_TRUE(r.next(data));
  EXPECT_EQ(data, "");
  EXPECT_EQ(r.offset(), 21u);
  ASSERT_TRUE(r.next(data));
  EXPECT_EQ(data.size(), 300u);
  EXPECT_EQ(r.index(), 2);
  EXPECT_FALSE(r.next(data));
  EXPECT_TRUE(r.skipped().empty());
}

TEST(TfRecordReader, EmptyInputHasNoRecords) {
  auto r = TfRecordReader::from_bytes("mem", "");
  std::string data;
  EXPECT_FALSE(r.next(data));
}

TEST(TfRecordReader, SkipMovesPastRecordsWithoutReadingThem) {
  auto r = TfRecordReader::from_bytes("mem", three_records());
  ASSERT_TRUE(r.skip());
  ASSERT_TRUE(r.skip());
  std::string data;
  ASSERT_TRUE(r.next(data));
  EXPECT_EQ(r.index(), 2);
  EXPECT_EQ(data, std::string(300, 'z'));
}

TEST(TfRecordReader, TruncatedHeaderNamesRecordAndOffset) {
  std::string bytes = three_records();
  bytes.resize(21 + 5);  // second record's header cut short
  auto r = TfRecordReader::from_bytes("cut.tfrecord", bytes);
  std::string data;
  ASSERT_TRUE(r.next(data));
  expect_error([&] { r.next(data); }, {"cut.tfrecord", "record 1", "byte 21", "truncated"});
}

TEST(TfRecordReader, TruncatedDataIsAnErrorEvenWhenSkipping) {
  std::string bytes = three_records();
  bytes.resize(bytes.size() - 10);
  auto r = TfRecordReader::from_bytes("cut.tfrecord", bytes, {.skip_corrupt = true});
  std::string data;
  ASSERT_TRUE(r.next(data));
  ASSERT_TRUE(r.next(data));
  expect_error([&] { r.next(data); }, {"record 2", "byte 37", "truncated record"});
}

TEST(TfRecordReader, BadLengthCrcIsFatal) {
  std::string bytes = three_records();
  bytes[21 + 8] ^= 0x01;  // second record's length CRC
  for (bool skip : {false, true}) {
    auto r = TfRecordReader::from_bytes("f", bytes, {.skip_corrupt = skip});
    std::string data;
    ASSERT_TRUE(r.next(data));
    expect_error([&] { r.next(data); }, {"record 1", "byte 21", "length CRC mismatch"});
  }
}

TEST(TfRecordReader, FlippedDataByteFailsOrIsSkipped) {
  std::string bytes = three_records();
  bytes[12 + 2] ^= 0x20;  // inside "alpha"
  {
    auto r = TfRecordReader::from_bytes("f", bytes);
    std::string data;
    expect_error([&] { r.next(data); }, {"record 0", "byte 0", "data CRC mismatch"});
  }
  auto r = TfRecordReader::from_bytes("f", bytes, {.skip_corrupt = true});
  std::string data;
  ASSERT_TRUE(r.next(data));
  EXPECT_EQ(r.index(), 1);
  ASSERT_EQ(r.skipped().size(), 1u);
  EXPECT_EQ(r.skipped()[0].index, 0);
  EXPECT_EQ(r.skipped()[0].offset, 0u);
  EXPECT_NE(r.skipped()[0].what.find("data CRC"), std::string::npos);
}

// A length with a correct CRC but beyond the limit is refused before any allocation.
TEST(TfRecordReader, OversizedLengthIsRefusedBeforeAllocating) {
  // Claims 1 TiB: only a check before allocating survives this.
  std::string header(12, '\0');
  const std::uint64_t huge = 1ull << 40;
  for (int i = 0; i < 8; ++i) header[i] = static_cast<char>((huge >> (8 * i)) & 0xFF);
  const std::uint32_t crc = mask_crc32c(crc32c(header.data(), 8));
  for (int i = 0; i < 4; ++i) header[8 + i] = static_cast<char>((crc >> (8 * i)) & 0xFF);
  auto r = TfRecordReader::from_bytes("f", header + "tail");
  std::string data;
  expect_error([&] { r.next(data); }, {"record 0", "truncated record", "1099511627776"});

  // Within the file but over the configured maximum: refused, or skipped when allowed.
  const std::string big = frame_tfrecord(std::string(100, 'x')) + frame_tfrecord("ok");
  auto strict = TfRecordReader::from_bytes("f", big, {.max_record_bytes = 50});
  expect_error([&] { strict.next(data); }, {"record 0", "exceeds the maximum record size 50"});
  auto lenient = TfRecordReader::from_bytes("f", big, {.max_record_bytes = 50, .skip_corrupt = true});
  ASSERT_TRUE(lenient.next(data));
  EXPECT_EQ(data, "ok");
  EXPECT_EQ(lenient.index(), 1);
  EXPECT_EQ(lenient.skipped().size(), 1u);
}

TEST(TfRecordReader, RejectLastThrowsOrRecords) {
  auto strict = TfRecordReader::from_bytes("f", three_records());
  std::string data;
  ASSERT_TRUE(strict.next(data));
  expect_error([&] { strict.reject_last("bad proto"); }, {"f record 0 at byte 0: bad proto"});
  auto lenient = TfRecordReader::from_bytes("f", three_records(), {.skip_corrupt = true});
  ASSERT_TRUE(lenient.next(data));
  lenient.reject_last("bad proto");
  EXPECT_EQ(lenient.skipped().size(), 1u);
}

TEST(TfRecordReader, MissingFileIsAnError) {
  expect_error([] { TfRecordReader r("/nonexistent/x.tfrecord"); }, {"/nonexistent/x.tfrecord"});
}

}  // namespace
}  // namespace imapsim
