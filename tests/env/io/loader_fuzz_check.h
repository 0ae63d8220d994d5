#pragma once
// The property both fuzzers check on one input: parse_womd_json returns a sound Scenario or
// throws imapsim::Error naming the source, and it agrees with nlohmann-json (the reference
// parser) on what is valid JSON. Any other exception escapes to the caller (a test failure or a
// libFuzzer crash report).
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "env/core/error.h"
#include "env/io/scenario_loader.h"

namespace imapsim::testing {

// "" when the property holds, else what went wrong.
inline std::string check_loader_on(std::string_view text) {
  const bool valid_json = nlohmann::json::accept(text);
  try {
    const Scenario s = parse_womd_json(text, "fuzz.json");
    if (!valid_json) return "the loader accepted text that nlohmann-json rejects";
    if (s.tracks.empty() || s.num_steps < s.current_step + 1) return "scenario without tracks or history";
    for (const Track& t : s.tracks) {
      const auto n = static_cast<std::size_t>(s.num_steps);
      if (t.valid.size() != n || t.position_m.size() != n || t.velocity_mps.size() != n || t.heading_rad.size() != n)
        return "track arrays of the wrong length";
      for (std::size_t k = 0; k < n; ++k)
        if (t.valid[k] && !(std::isfinite(t.position_m[k].x) && std::isfinite(t.position_m[k].y) &&
                            std::isfinite(t.velocity_mps[k].x) && std::isfinite(t.heading_rad[k])))
          return "non-finite value at a valid step";
    }
    if (s.ego_index < 0 || !s.ego().valid_at(s.current_step)) return "ego not valid at the current step";
  } catch (const Error& e) {
    const std::string message = e.what();
    if (message.find("fuzz.json") == std::string::npos) return "message does not name the source: " + message;
    if (valid_json && message.find("invalid JSON") != std::string::npos)
      return "the loader called valid JSON invalid: " + message;
  }
  return "";
}

}  // namespace imapsim::testing
