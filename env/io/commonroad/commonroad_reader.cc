// CommonRoad XML -> RawDocument in one streaming pass with expat (Debian libexpat1-dev).
//
// Why expat: the reader needs a few dozen values per obstacle state out of files where nine in
// ten bytes are markup, so a SAX parser that never builds a tree is the fastest of the Debian
// options (libxml2's tree, tinyxml2's DOM and pugixml all materialise every node first). Expat
// reports line and column for every error, is fuzzed continuously upstream (OSS-Fuzz), limits
// entity amplification since 2.4, and is a plain C library with a CMake find module.
//
// Expat calls back through C frames, which an exception must not cross: a handler that finds a
// problem stores the message and stops the parser; read_commonroad_document() throws after
// XML_Parse returns.
#include "env/io/commonroad/commonroad_reader.h"

#include <expat.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "env/core/error.h"

namespace imapsim::commonroad {

namespace {

// The elements the reader looks at; everything else is kOther and its subtree is skipped.
enum class Tag : std::uint8_t {
  kNone, kOther, kCommonRoad, kLanelet, kDynamicObstacle, kStaticObstacle, kLeftBound,
  kRightBound, kPoint, kX, kY, kPredecessor, kSuccessor, kAdjacentLeft, kAdjacentRight, kType,
  kShape, kRectangle, kCircle, kLength, kWidth, kRadius, kInitialState, kTrajectory, kState,
  kPosition, kOrientation, kTime, kVelocity, kExact, kIntervalStart, kIntervalEnd
};

struct TagName {
  std::string_view name;
  Tag tag;
};
// Most frequent first: states dominate the files.
constexpr TagName kTags[] = {
    {"x", Tag::kX}, {"y", Tag::kY}, {"point", Tag::kPoint}, {"exact", Tag::kExact},
    {"state", Tag::kState}, {"time", Tag::kTime}, {"position", Tag::kPosition},
    {"orientation", Tag::kOrientation}, {"velocity", Tag::kVelocity},
    {"lanelet", Tag::kLanelet}, {"leftBound", Tag::kLeftBound}, {"rightBound", Tag::kRightBound},
    {"predecessor", Tag::kPredecessor}, {"successor", Tag::kSuccessor},
    {"adjacentLeft", Tag::kAdjacentLeft}, {"adjacentRight", Tag::kAdjacentRight},
    {"dynamicObstacle", Tag::kDynamicObstacle}, {"staticObstacle", Tag::kStaticObstacle},
    {"type", Tag::kType}, {"shape", Tag::kShape}, {"rectangle", Tag::kRectangle},
    {"circle", Tag::kCircle}, {"length", Tag::kLength}, {"width", Tag::kWidth},
    {"radius", Tag::kRadius}, {"initialState", Tag::kInitialState},
    {"trajectory", Tag::kTrajectory}, {"intervalStart", Tag::kIntervalStart},
    {"intervalEnd", Tag::kIntervalEnd}, {"commonRoad", Tag::kCommonRoad},
};

Tag tag_of(const char* name) {
  const std::string_view n(name);
  for (const auto& t : kTags)
    if (t.name[0] == n[0] && t.name == n) return t.tag;
  return Tag::kOther;
}

std::string_view name_of(Tag tag) {
  for (const auto& t : kTags)
    if (t.tag == tag) return t.name;
  return "?";
}

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

// XML Schema numbers may carry a leading '+', which from_chars does not take.
std::string_view unsigned_prefix(std::string_view s) {
  return s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+' ? s.substr(1) : s;
}

std::optional<double> parse_double(std::string_view text) {
  const std::string_view s = unsigned_prefix(trim(text));
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::int64_t> parse_int(std::string_view text) {
  const std::string_view s = unsigned_prefix(trim(text));
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

const char* attribute(const char** attrs, const char* key) {
  for (int i = 0; attrs[i]; i += 2)
    if (std::strcmp(attrs[i], key) == 0) return attrs[i + 1];
  return nullptr;
}

class Reader {
 public:
  Reader(const std::string& source) : source_(source) {}

  RawDocument run(std::string_view text) {
    parser_ = XML_ParserCreate(nullptr);
    if (!parser_) IMAPSIM_FAIL(source_, ": cannot create an XML parser (out of memory)");
    XML_SetUserData(parser_, this);
    XML_SetElementHandler(parser_, &Reader::start_cb, &Reader::end_cb);
    XML_SetStartDoctypeDeclHandler(parser_, &Reader::doctype_cb);
    // XML_Parse takes an int length: feed large texts in pieces.
    constexpr std::size_t kChunk = std::size_t{1} << 26;
    bool ok = true;
    std::size_t at = 0;
    do {
      const std::size_t n = std::min(kChunk, text.size() - at);
      const bool last = at + n == text.size();
      ok = XML_Parse(parser_, text.data() + at, static_cast<int>(n), last) == XML_STATUS_OK;
      at += n;
    } while (ok && at < text.size());
    std::string problem;
    if (!ok) {
      problem = failed_ ? error_
                        : detail::concat(source_, ": line ", XML_GetCurrentLineNumber(parser_), ", column ",
                                         XML_GetCurrentColumnNumber(parser_), ": malformed XML: ",
                                         XML_ErrorString(XML_GetErrorCode(parser_)), context_suffix());
    }
    XML_ParserFree(parser_);
    parser_ = nullptr;
    if (!problem.empty()) throw Error(problem);
    offsets_to_lines(text);
    return std::move(doc_);
  }

 private:
  static void start_cb(void* self, const XML_Char* name, const XML_Char** attrs) {
    static_cast<Reader*>(self)->guard([&](Reader& r) { r.on_start(name, attrs); });
  }
  static void end_cb(void* self, const XML_Char*) {
    static_cast<Reader*>(self)->guard([](Reader& r) { r.on_end(); });
  }
  static void text_cb(void* self, const XML_Char* s, int len) {
    auto* r = static_cast<Reader*>(self);
    if (r->capture_ && !r->failed_) r->guard([&](Reader& rr) { rr.text_.append(s, static_cast<std::size_t>(len)); });
  }
  static void doctype_cb(void* self, const XML_Char*, const XML_Char*, const XML_Char*, int) {
    static_cast<Reader*>(self)->fail("a DOCTYPE declaration is refused (CommonRoad files have none, and entities in it could expand without bound)");
  }

  // No exception may leave a handler (see the file comment).
  template <typename Fn>
  void guard(Fn&& fn) {
    if (failed_) return;
    try {
      fn(*this);
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }

  void fail(const std::string& what) {
    if (failed_) return;
    failed_ = true;
    error_ = detail::concat(source_, ": line ", XML_GetCurrentLineNumber(parser_), ": ", context_prefix(), what);
    XML_StopParser(parser_, XML_FALSE);
  }

  std::string context_prefix() const {
    if (in_lanelet_) return detail::concat("lanelet ", doc_.lanelets.back().id, ": ");
    if (in_obstacle_) {
      const RawObstacle& o = doc_.obstacles.back();
      return detail::concat(o.is_static ? "staticObstacle " : "dynamicObstacle ", o.id, ": ");
    }
    return "";
  }
  std::string context_suffix() const {
    const std::string p = context_prefix();
    return p.empty() ? "" : " (in " + p.substr(0, p.size() - 2) + ")";
  }

  std::int64_t id_attribute(const char** attrs, const char* key, std::string_view element) {
    const char* v = attribute(attrs, key);
    if (!v) {
      fail(detail::concat("<", element, "> without a '", key, "' attribute"));
      return -1;
    }
    const auto id = parse_int(v);
    if (!id) fail(detail::concat("<", element, "> ", key, "=\"", v, "\" is not an integer"));
    return id.value_or(-1);
  }

  // Elements remember where they start for later messages. Expat's own line count is paid on
  // every call (it rescans the text since the last one), so the byte offset is stored here and
  // turned into a line number in one pass at the end (files are at most 1 GiB: an int holds it).
  int offset() const { return static_cast<int>(XML_GetCurrentByteIndex(parser_)); }

  void offsets_to_lines(std::string_view text) {
    std::vector<int*> fields;
    for (RawLanelet& l : doc_.lanelets) fields.push_back(&l.line);
    for (RawObstacle& o : doc_.obstacles) {
      fields.push_back(&o.line);
      if (o.initial) fields.push_back(&o.initial->line);
      for (RawState& st : o.trajectory) fields.push_back(&st.line);
    }
    std::sort(fields.begin(), fields.end(), [](const int* a, const int* b) { return *a < *b; });
    std::size_t at = 0;
    int line = 1;
    for (int* f : fields) {
      const auto to = std::min(static_cast<std::size_t>(std::max(*f, 0)), text.size());
      line += static_cast<int>(std::count(text.begin() + static_cast<std::ptrdiff_t>(at), text.begin() + static_cast<std::ptrdiff_t>(to), '\n'));
      at = to;
      *f = line;
    }
  }

  void skip() { skip_depth_ = stack_.size(); }
  void capture() {
    capture_ = true;
    // Text is wanted only inside leaf values: expat skips the indentation between elements when
    // no handler is set, and most of the file's text is indentation.
    XML_SetCharacterDataHandler(parser_, &Reader::text_cb);
    text_.clear();
  }
  void stop_capture() {
    if (!capture_) return;
    capture_ = false;
    XML_SetCharacterDataHandler(parser_, nullptr);
  }
  void begin_point(bool for_state) {
    point_for_state_ = for_state;
    px_.reset();
    py_.reset();
  }

  void on_start(const char* name, const char** attrs) {
    const Tag tag = tag_of(name);
    const std::size_t depth = stack_.size();
    const Tag parent = depth ? stack_.back() : Tag::kNone;
    stack_.push_back(tag);
    stop_capture();
    if (skip_depth_) return;
    if (depth == 0) return start_root(tag, name, attrs);
    if (depth == 1) return start_top(tag, attrs);
    if (in_lanelet_) return start_in_lanelet(tag, parent, attrs);
    start_in_obstacle(tag, parent, name);
  }

  void start_root(Tag tag, const char* name, const char** attrs) {
    if (tag != Tag::kCommonRoad)
      return fail(detail::concat("root element is <", name, ">, not <commonRoad>: not a CommonRoad scenario"));
    if (const char* v = attribute(attrs, "commonRoadVersion")) doc_.version = v;
    if (const char* v = attribute(attrs, "benchmarkID")) doc_.benchmark_id = v;
    if (const char* v = attribute(attrs, "timeStepSize")) {
      doc_.time_step_s = parse_double(v);
      if (!doc_.time_step_s) fail(detail::concat("<commonRoad> timeStepSize=\"", v, "\" is not a number"));
    }
  }

  void start_top(Tag tag, const char** attrs) {
    if (tag == Tag::kLanelet) {
      RawLanelet& l = doc_.lanelets.emplace_back();
      l.line = offset();
      l.id = id_attribute(attrs, "id", "lanelet");
      in_lanelet_ = true;
    } else if (tag == Tag::kDynamicObstacle || tag == Tag::kStaticObstacle) {
      RawObstacle& o = doc_.obstacles.emplace_back();
      o.line = offset();
      o.is_static = tag == Tag::kStaticObstacle;
      o.id = id_attribute(attrs, "id", name_of(tag));
      in_obstacle_ = true;
    } else {
      skip();  // traffic signs and lights, intersections, planning problems, tags, location
    }
  }

  void start_in_lanelet(Tag tag, Tag parent, const char** attrs) {
    RawLanelet& l = doc_.lanelets.back();
    if (parent == Tag::kLanelet) {
      switch (tag) {
        case Tag::kLeftBound:
        case Tag::kRightBound: {
          bound_ = tag == Tag::kLeftBound ? &l.left : &l.right;
          if (bound_->present) return fail(detail::concat("more than one <", name_of(tag), ">"));
          bound_->present = true;
          return;
        }
        case Tag::kPredecessor:
        case Tag::kSuccessor:
          (tag == Tag::kSuccessor ? l.successors : l.predecessors).push_back(id_attribute(attrs, "ref", name_of(tag)));
          return;
        case Tag::kAdjacentLeft:
        case Tag::kAdjacentRight: {
          auto& adjacent = tag == Tag::kAdjacentLeft ? l.adjacent_left : l.adjacent_right;
          if (adjacent) return fail(detail::concat("more than one <", name_of(tag), ">"));
          const char* dir = attribute(attrs, "drivingDir");
          const std::string_view d = dir ? dir : "";
          if (d != "same" && d != "opposite")
            return fail(detail::concat("<", name_of(tag), "> drivingDir=\"", d, "\" is neither \"same\" nor \"opposite\""));
          adjacent = Adjacent{id_attribute(attrs, "ref", name_of(tag)), d == "same"};
          return;
        }
        default: return skip();  // lineMarking, laneletType, sign/light refs, stopLine, ...
      }
    }
    if ((parent == Tag::kLeftBound || parent == Tag::kRightBound) && tag == Tag::kPoint) return begin_point(false);
    if (parent == Tag::kPoint && (tag == Tag::kX || tag == Tag::kY)) return capture();
    skip();
  }

  void start_in_obstacle(Tag tag, Tag parent, const char* name) {
    RawObstacle& o = doc_.obstacles.back();
    switch (parent) {
      case Tag::kDynamicObstacle:
      case Tag::kStaticObstacle:
        if (tag == Tag::kType) return capture();
        if (tag == Tag::kShape) return;
        if (tag == Tag::kInitialState) {
          if (o.initial) return fail("more than one <initialState>");
          state_ = &o.initial.emplace();
          state_->line = offset();
          return;
        }
        if (tag == Tag::kTrajectory) {
          if (o.has_trajectory) return fail("more than one <trajectory>");
          o.has_trajectory = true;
          return;
        }
        return skip();  // occupancySet, signalSeries, ...
      case Tag::kShape:
        if (tag != Tag::kRectangle && tag != Tag::kCircle)
          return fail(detail::concat("unknown shape <", name, "> (known: rectangle, circle)"));
        if (o.shape != ShapeKind::kNone) return fail("<shape> holds more than one shape");
        o.shape = tag == Tag::kRectangle ? ShapeKind::kRectangle : ShapeKind::kCircle;
        return;
      case Tag::kRectangle:
        if (tag == Tag::kLength || tag == Tag::kWidth) return capture();
        return skip();  // orientation, center
      case Tag::kCircle:
        if (tag == Tag::kRadius) return capture();
        return skip();
      case Tag::kTrajectory:
        if (tag != Tag::kState) return skip();
        state_ = &o.trajectory.emplace_back();
        state_->line = offset();
        return;
      case Tag::kInitialState:
      case Tag::kState:
        if (tag == Tag::kPosition || tag == Tag::kOrientation || tag == Tag::kTime || tag == Tag::kVelocity) return;
        return skip();  // acceleration, yawRate, slipAngle, ...
      case Tag::kPosition:
        if (tag == Tag::kPoint) return begin_point(true);
        return fail(detail::concat("<position> holds <", name, ">, not a <point> (a recorded state has an exact position)"));
      case Tag::kOrientation:
      case Tag::kTime:
      case Tag::kVelocity:
        if (tag == Tag::kExact) return capture();
        if (tag == Tag::kIntervalStart || tag == Tag::kIntervalEnd)
          return fail(detail::concat("<", name_of(parent), "> is an interval, not an <exact> value (a recorded state has exact values)"));
        return skip();
      case Tag::kPoint:
        if (tag == Tag::kX || tag == Tag::kY) return capture();
        return skip();  // z
      default: return skip();
    }
  }

  void on_end() {
    const Tag tag = stack_.back();
    if (skip_depth_) {
      if (stack_.size() == skip_depth_) skip_depth_ = 0;
      stack_.pop_back();
      return;
    }
    const Tag parent = stack_.size() >= 2 ? stack_[stack_.size() - 2] : Tag::kNone;
    if (capture_) {
      stop_capture();
      finish_leaf(tag, parent);
    } else if (tag == Tag::kPoint) {
      finish_point();
    } else if (tag == Tag::kLanelet || tag == Tag::kDynamicObstacle || tag == Tag::kStaticObstacle) {
      if (stack_.size() == 2) in_lanelet_ = in_obstacle_ = false;
    } else if (tag == Tag::kInitialState || tag == Tag::kState) {
      state_ = nullptr;
    }
    stack_.pop_back();
  }

  double number(Tag tag) {
    const auto v = parse_double(text_);
    if (!v) fail(detail::concat("<", name_of(tag), "> \"", trim(text_).substr(0, 40), "\" is not a finite number"));
    return v.value_or(0.0);
  }

  template <typename T>
  void set_once(std::optional<T>& slot, T value, Tag tag) {
    if (slot) return fail(detail::concat("more than one <", name_of(tag), ">"));
    slot = value;
  }

  void finish_leaf(Tag tag, Tag parent) {
    if (tag == Tag::kX) return set_once(px_, number(tag), tag);
    if (tag == Tag::kY) return set_once(py_, number(tag), tag);
    RawObstacle& o = doc_.obstacles.back();
    if (tag == Tag::kExact) {
      if (parent == Tag::kTime) {
        const auto t = parse_int(text_);
        if (!t) return fail(detail::concat("<time> \"", trim(text_).substr(0, 40), "\" is not an integer step"));
        return set_once(state_->time, *t, parent);
      }
      if (parent == Tag::kOrientation) return set_once(state_->orientation_rad, number(parent), parent);
      return set_once(state_->velocity_mps, number(parent), parent);
    }
    if (tag == Tag::kType) return set_once(o.type, std::string(trim(text_)), tag);
    if (tag == Tag::kLength) return set_once(o.length_m, number(tag), tag);
    if (tag == Tag::kWidth) return set_once(o.width_m, number(tag), tag);
    if (tag == Tag::kRadius) return set_once(o.radius_m, number(tag), tag);
  }

  void finish_point() {
    if (!px_ || !py_) return fail(detail::concat("<point> without <", px_ ? "y" : "x", ">"));
    const Vec2 p{*px_, *py_};
    if (!point_for_state_) return bound_->points_m.push_back(p);
    set_once(state_->position_m, p, Tag::kPosition);
  }

  const std::string& source_;
  XML_Parser parser_ = nullptr;
  RawDocument doc_;
  std::vector<Tag> stack_;
  std::size_t skip_depth_ = 0;  // > 0: inside a skipped element opened at this depth
  bool in_lanelet_ = false, in_obstacle_ = false;
  LaneletBound* bound_ = nullptr;
  RawState* state_ = nullptr;
  bool point_for_state_ = false;
  std::optional<double> px_, py_;
  bool capture_ = false;
  std::string text_;
  bool failed_ = false;
  std::string error_;
};

}  // namespace

RawDocument read_commonroad_document(std::string_view text, const std::string& source) {
  return Reader(source).run(text);
}

}  // namespace imapsim::commonroad
