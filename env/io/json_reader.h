#pragma once
// A strict JSON (RFC 8259) pull reader over an in-memory buffer, internal to imapsim_io.
//
// Why hand-written instead of nlohmann-json: on a 1.8 MB WOMD scene nlohmann's DOM parse ran at
// about 86 MB/s and its SAX interface, with a handler that only stores numbers, at about 84 MB/s
// (g++ 12 -O2, this machine); the loader's goal is >= 100 MB/s. A pull reader lets the WOMD
// schema code read values straight into Scenario fields in one pass, and it knows the JSON path
// of every value for error messages. nlohmann-json stays the reference: the loader's fuzz test
// checks that this reader rejects exactly the texts nlohmann rejects.
//
// Every failure throws imapsim::Error "<source>: invalid JSON at byte N (line L, column C) in
// <path>: <what>" for syntax, or "<source>: <path>: <what>" for schema errors raised via fail().
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace imapsim::io {

enum class JsonKind : std::uint8_t { kObject, kArray, kString, kNumber, kBool, kNull };
std::string_view to_string(JsonKind kind);

class JsonReader {
 public:
  // `text` must outlive the reader; `source` names it in messages (a file path).
  JsonReader(std::string_view text, std::string source);

  // Kind of the next value (skips whitespace); fails on anything that cannot start a value,
  // naming NaN/Infinity literals (which Python writes by default) explicitly.
  JsonKind peek();

  // Objects: begin_object(); while (next_key()) { read the value via key() }.
  void begin_object();
  // Advances to the next member; false at the closing '}'. The key is available via key().
  bool next_key();
  const std::string& key() const { return stack_.back().key; }

  // Arrays: begin_array(); while (next_element()) { read one value }.
  void begin_array();
  bool next_element();

  // Scalars; each fails with the JSON path when the next value has another kind.
  double read_double();         // any JSON number; one that overflows a double (1e400) fails
  std::int64_t read_int();      // an integer literal in int64 range; 3.7 or 1e2 are errors
  bool read_bool();
  std::string read_string();
  void skip_value();            // any value, nested at most kMaxDepth levels

  // Fails unless only whitespace follows the top-level value.
  void finish();

  // Current JSON path, e.g. "objects[3].heading[12]" ("(root)" at top level).
  std::string path() const;
  const std::string& source() const { return source_; }

  // Throws "<source>: <path>: <what>" at the current position.
  [[noreturn]] void fail(const std::string& what) const;

  static constexpr int kMaxDepth = 64;

 private:
  struct Frame {
    bool is_array = false;
    bool first = true;       // no member/element read yet
    std::int64_t index = -1; // array element index
    std::string key;         // object member key
  };

  [[noreturn]] void syntax_error(std::size_t at, const std::string& what) const;
  void skip_ws();
  void expect_kind(JsonKind want);
  std::string_view scan_number();
  double to_double(std::string_view token) const;
  void scan_string_into(std::string& out);
  void push(bool is_array);

  std::string_view text_;
  std::size_t pos_ = 0;
  std::string source_;
  std::vector<Frame> stack_;
};

}  // namespace imapsim::io
