#pragma once
// The property that the libFuzzer target (commonroad_fuzz.cc) and the bounded CI run
// (commonroad_fuzz_smoke_test.cc) check on one input: parse_commonroad_xml returns a sound
// Scenario or throws imapsim::Error naming the source. Any other exception escapes to the
// caller (a test failure or a libFuzzer crash report); a crash or sanitizer report is a bug.
#include <cmath>
#include <string>
#include <string_view>

#include "env/core/error.h"
#include "env/io/commonroad/commonroad_xml.h"

namespace imapsim::testing {

// "" when the property holds, else what went wrong.
inline std::string check_commonroad_on(std::string_view text) {
  try {
    const Scenario s = parse_commonroad_xml(text, "fuzz.xml");
    if (s.tracks.empty() || s.num_steps < 1 || s.current_step >= s.num_steps) return "scene without tracks or steps";
    const auto n = static_cast<std::size_t>(s.num_steps);
    for (const Track& t : s.tracks) {
      if (t.valid.size() != n || t.position_m.size() != n || t.velocity_mps.size() != n || t.heading_rad.size() != n)
        return "track arrays of the wrong length";
      if (!(t.length_m > 0 && t.width_m > 0)) return "track without a size";
      for (std::size_t k = 0; k < n; ++k)
        if (t.valid[k] && !(std::isfinite(t.position_m[k].x) && std::isfinite(t.position_m[k].y) &&
                            std::isfinite(t.velocity_mps[k].x) && std::isfinite(t.velocity_mps[k].y) &&
                            std::isfinite(t.heading_rad[k])))
          return "non-finite value at a valid step";
    }
    for (const Polyline& p : s.road_graph.polylines()) {
      if (p.points_m.size() < 2) return "road polyline with fewer than two points";
      for (const Vec2& q : p.points_m)
        if (!std::isfinite(q.x) || !std::isfinite(q.y)) return "non-finite road point";
    }
    if (s.ego_index < 0 || !s.ego().valid_at(s.current_step)) return "ego not valid at the current step";
  } catch (const Error& e) {
    const std::string message = e.what();
    if (message.find("fuzz.xml") == std::string::npos) return "message does not name the source: " + message;
  }
  return "";
}

}  // namespace imapsim::testing
