#include "env/io/json_reader.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <system_error>

#include "env/core/error.h"

namespace imapsim::io {

namespace {

constexpr std::array<std::string_view, 6> kKindNames = {"an object", "an array", "a string",
                                                        "a number",  "a boolean", "null"};

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// A byte as it should appear in a message: printable ASCII as is, everything else as \xNN.
std::string show_byte(unsigned char c) {
  if (c >= 0x20 && c < 0x7f) return std::string("'") + static_cast<char>(c) + "'";
  static constexpr char kHex[] = "0123456789abcdef";
  return std::string("byte \\x") + kHex[c >> 4] + kHex[c & 15];
}

bool is_identifier(const std::string& key) {
  if (key.empty()) return false;
  for (char c : key)
    if (!(is_digit(c) || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_')) return false;
  return !is_digit(key[0]);
}

void append_utf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

}  // namespace

std::string_view to_string(JsonKind kind) { return kKindNames.at(static_cast<int>(kind)); }

JsonReader::JsonReader(std::string_view text, std::string source)
    : text_(text), source_(std::move(source)) {
  stack_.reserve(16);
  // A UTF-8 byte order mark is allowed before the value (nlohmann-json skips it as well).
  if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
}

std::string JsonReader::path() const {
  std::string out;
  for (const Frame& f : stack_) {
    if (f.is_array) {
      if (f.index >= 0) out.append("[").append(std::to_string(f.index)).append("]");
    } else if (!f.first) {
      if (is_identifier(f.key)) {
        if (!out.empty()) out += '.';
        out += f.key;
      } else {
        out.append("[\"").append(f.key).append("\"]");
      }
    }
  }
  return out.empty() ? "(root)" : out;
}

void JsonReader::fail(const std::string& what) const { IMAPSIM_FAIL(source_, ": ", path(), ": ", what); }

void JsonReader::syntax_error(std::size_t at, const std::string& what) const {
  at = std::min(at, text_.size());
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < at; ++i) {
    if (text_[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  IMAPSIM_FAIL(source_, ": invalid JSON at byte ", at, " (line ", line, ", column ", column, ")",
               stack_.empty() ? "" : " in " + path(), ": ", what);
}

void JsonReader::skip_ws() {
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (c != ' ' && c != '\n' && c != '\r' && c != '\t') return;
    ++pos_;
  }
}

JsonKind JsonReader::peek() {
  skip_ws();
  if (pos_ >= text_.size()) syntax_error(pos_, "unexpected end of input where a value should start (truncated file?)");
  const char c = text_[pos_];
  switch (c) {
    case '{': return JsonKind::kObject;
    case '[': return JsonKind::kArray;
    case '"': return JsonKind::kString;
    case 't':
    case 'f': return JsonKind::kBool;
    case 'n': return JsonKind::kNull;
    default: break;
  }
  if (is_digit(c) || c == '-') {
    if (c == '-' && pos_ + 1 < text_.size() && text_[pos_ + 1] == 'I')
      syntax_error(pos_, "-Infinity is not valid JSON (Python's json.dump writes it unless allow_nan=False)");
    return JsonKind::kNumber;
  }
  if (c == 'N' || c == 'I')
    syntax_error(pos_, "NaN/Infinity literals are not valid JSON (Python's json.dump writes them unless allow_nan=False)");
  syntax_error(pos_, "unexpected " + show_byte(static_cast<unsigned char>(c)) + " where a value should start");
}

void JsonReader::expect_kind(JsonKind want) {
  const JsonKind got = peek();
  if (got == want) return;
  const std::string_view snippet = text_.substr(pos_, 24);
  fail(std::string("expected ") + std::string(to_string(want)) + " but found " +
       std::string(to_string(got)) + " (" + std::string(snippet) + (snippet.size() == 24 ? "...)" : ")"));
}

void JsonReader::push(bool is_array) {
  if (static_cast<int>(stack_.size()) >= kMaxDepth)
    fail("values nested deeper than " + std::to_string(kMaxDepth) + " levels");
  Frame& f = stack_.emplace_back();
  f.is_array = is_array;
}

void JsonReader::begin_object() {
  expect_kind(JsonKind::kObject);
  ++pos_;
  push(false);
}

bool JsonReader::next_key() {
  IMAPSIM_CHECK(!stack_.empty() && !stack_.back().is_array, "next_key outside an object");
  Frame& f = stack_.back();
  skip_ws();
  if (pos_ >= text_.size()) syntax_error(pos_, "unexpected end of input inside an object (truncated file?)");
  if (text_[pos_] == '}') {
    ++pos_;
    stack_.pop_back();
    return false;
  }
  if (!f.first) {
    if (text_[pos_] != ',')
      syntax_error(pos_, "expected ',' or '}' after an object member, found " +
                             show_byte(static_cast<unsigned char>(text_[pos_])));
    ++pos_;
    skip_ws();
  }
  if (pos_ >= text_.size()) syntax_error(pos_, "unexpected end of input inside an object (truncated file?)");
  if (text_[pos_] != '"')
    syntax_error(pos_, "expected a string key, found " + show_byte(static_cast<unsigned char>(text_[pos_])));
  f.first = false;
  scan_string_into(f.key);
  skip_ws();
  if (pos_ >= text_.size()) syntax_error(pos_, "unexpected end of input after a key (truncated file?)");
  if (text_[pos_] != ':')
    syntax_error(pos_, "expected ':' after a key, found " + show_byte(static_cast<unsigned char>(text_[pos_])));
  ++pos_;
  return true;
}

void JsonReader::begin_array() {
  expect_kind(JsonKind::kArray);
  ++pos_;
  push(true);
}

bool JsonReader::next_element() {
  IMAPSIM_CHECK(!stack_.empty() && stack_.back().is_array, "next_element outside an array");
  Frame& f = stack_.back();
  skip_ws();
  if (pos_ >= text_.size()) syntax_error(pos_, "unexpected end of input inside an array (truncated file?)");
  if (text_[pos_] == ']') {  // "[1,]" never gets here: the value after ',' fails in peek()
    ++pos_;
    stack_.pop_back();
    return false;
  }
  if (!f.first) {
    if (text_[pos_] != ',')
      syntax_error(pos_, "expected ',' or ']' after an array element, found " +
                             show_byte(static_cast<unsigned char>(text_[pos_])));
    ++pos_;
  }
  f.first = false;
  ++f.index;
  return true;
}

std::string_view JsonReader::scan_number() {
  expect_kind(JsonKind::kNumber);
  const std::size_t start = pos_;
  const std::size_t n = text_.size();
  auto digits = [&](const char* what) {
    if (pos_ >= n || !is_digit(text_[pos_])) syntax_error(pos_, std::string("invalid number: expected a digit ") + what);
    while (pos_ < n && is_digit(text_[pos_])) ++pos_;
  };
  if (text_[pos_] == '-') ++pos_;
  if (pos_ < n && text_[pos_] == '0')
    ++pos_;
  else
    digits("after '-'");
  if (pos_ < n && text_[pos_] == '.') {
    ++pos_;
    digits("after '.'");
  }
  if (pos_ < n && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
    ++pos_;
    if (pos_ < n && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
    digits("in the exponent");
  }
  return text_.substr(start, pos_ - start);
}

double JsonReader::to_double(std::string_view tok) const {
  double value = 0.0;
  const auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), value);
  if (ec == std::errc::result_out_of_range) {
    // from_chars leaves the value unset on overflow and underflow; strtod tells them apart
    // (+-HUGE_VAL vs. a tiny or zero value).
    const std::string copy(tok);
    value = std::strtod(copy.c_str(), nullptr);
  } else if (ec != std::errc() || end != tok.data() + tok.size()) {
    fail("cannot convert number " + std::string(tok));
  }
  // nlohmann-json rejects such literals too ("number overflow"); they are never a real value.
  if (!std::isfinite(value))
    syntax_error(static_cast<std::size_t>(tok.data() - text_.data()),
                 "number " + std::string(tok) + " overflows a double");
  return value;
}

double JsonReader::read_double() { return to_double(scan_number()); }

std::int64_t JsonReader::read_int() {
  const std::string_view tok = scan_number();
  if (tok.find_first_of(".eE") != std::string_view::npos)
    fail("expected an integer but found " + std::string(tok));
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), value);
  if (ec != std::errc() || end != tok.data() + tok.size())
    fail("integer " + std::string(tok) + " is out of the 64-bit range");
  return value;
}

bool JsonReader::read_bool() {
  expect_kind(JsonKind::kBool);
  if (text_.substr(pos_, 4) == "true") {
    pos_ += 4;
    return true;
  }
  if (text_.substr(pos_, 5) == "false") {
    pos_ += 5;
    return false;
  }
  syntax_error(pos_, "invalid literal (expected true or false)");
}

std::string JsonReader::read_string() {
  expect_kind(JsonKind::kString);
  std::string out;
  scan_string_into(out);
  return out;
}

void JsonReader::scan_string_into(std::string& out) {
  out.clear();
  const std::size_t open = pos_;
  const std::size_t n = text_.size();
  ++pos_;  // opening quote
  auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text_[i]); };
  auto need = [&](std::size_t count) {
    if (pos_ + count > n) syntax_error(open, "unterminated string (truncated file?)");
  };
  while (true) {
    const std::size_t run = pos_;
    while (pos_ < n && byte(pos_) >= 0x20 && byte(pos_) < 0x80 && text_[pos_] != '"' && text_[pos_] != '\\') ++pos_;
    out.append(text_.data() + run, pos_ - run);
    if (pos_ >= n) syntax_error(open, "unterminated string (truncated file?)");
    const unsigned char c = byte(pos_);
    if (c == '"') {
      ++pos_;
      return;
    }
    if (c < 0x20) syntax_error(pos_, "control character " + show_byte(c) + " inside a string must be escaped");
    if (c == '\\') {
      need(2);
      const char e = text_[pos_ + 1];
      pos_ += 2;
      switch (e) {
        case '"': out += '"'; continue;
        case '\\': out += '\\'; continue;
        case '/': out += '/'; continue;
        case 'b': out += '\b'; continue;
        case 'f': out += '\f'; continue;
        case 'n': out += '\n'; continue;
        case 'r': out += '\r'; continue;
        case 't': out += '\t'; continue;
        case 'u': break;
        default: syntax_error(pos_ - 1, "invalid escape \\" + std::string(1, e) + " in a string");
      }
      auto hex4 = [&]() -> std::uint32_t {
        need(4);
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i) {
          const char h = text_[pos_ + i];
          v <<= 4;
          if (is_digit(h)) v |= static_cast<std::uint32_t>(h - '0');
          else if (h >= 'a' && h <= 'f') v |= static_cast<std::uint32_t>(h - 'a' + 10);
          else if (h >= 'A' && h <= 'F') v |= static_cast<std::uint32_t>(h - 'A' + 10);
          else syntax_error(pos_ + i, "invalid \\u escape: expected 4 hex digits");
        }
        pos_ += 4;
        return v;
      };
      std::uint32_t cp = hex4();
      if (cp >= 0xDC00 && cp <= 0xDFFF) syntax_error(pos_ - 6, "lone low surrogate in a \\u escape");
      if (cp >= 0xD800 && cp <= 0xDBFF) {
        if (pos_ + 2 > n || text_[pos_] != '\\' || text_[pos_ + 1] != 'u')
          syntax_error(pos_, "high surrogate in a \\u escape must be followed by a low surrogate");
        pos_ += 2;
        const std::uint32_t low = hex4();
        if (low < 0xDC00 || low > 0xDFFF)
          syntax_error(pos_ - 6, "high surrogate in a \\u escape must be followed by a low surrogate");
        cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
      }
      append_utf8(out, cp);
      continue;
    }
    // Non-ASCII: accept well-formed UTF-8 only (RFC 3629 ranges), as nlohmann-json does.
    std::size_t len = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) len = 2;
    else if (c == 0xE0) len = 3, lo = 0xA0;
    else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) len = 3;
    else if (c == 0xED) len = 3, hi = 0x9F;
    else if (c == 0xF0) len = 4, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3) len = 4;
    else if (c == 0xF4) len = 4, hi = 0x8F;
    else syntax_error(pos_, "invalid UTF-8 " + show_byte(c) + " in a string");
    if (pos_ + len > n) syntax_error(pos_, "invalid UTF-8 sequence cut off by the end of input");
    for (std::size_t i = 1; i < len; ++i) {
      const unsigned char b = byte(pos_ + i);
      if (b < (i == 1 ? lo : 0x80) || b > (i == 1 ? hi : 0xBF))
        syntax_error(pos_ + i, "invalid UTF-8 continuation " + show_byte(b) + " in a string");
    }
    out.append(text_.data() + pos_, len);
    pos_ += len;
  }
}

void JsonReader::skip_value() {
  switch (peek()) {
    case JsonKind::kObject:
      begin_object();
      while (next_key()) skip_value();
      return;
    case JsonKind::kArray:
      begin_array();
      while (next_element()) skip_value();
      return;
    case JsonKind::kString: {
      std::string scratch;
      scan_string_into(scratch);
      return;
    }
    case JsonKind::kNumber: to_double(scan_number()); return;
    case JsonKind::kBool: read_bool(); return;
    case JsonKind::kNull:
      if (text_.substr(pos_, 4) != "null") syntax_error(pos_, "invalid literal (expected null)");
      pos_ += 4;
      return;
  }
}

void JsonReader::finish() {
  skip_ws();
  if (pos_ != text_.size())
    syntax_error(pos_, "unexpected " + show_byte(static_cast<unsigned char>(text_[pos_])) +
                           " after the end of the top-level value");
}

}  // namespace imapsim::io
