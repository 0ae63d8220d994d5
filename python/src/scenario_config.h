#pragma once
// Scenario configs for the Python package: a scenario YAML or a data file, with keyword
// overrides merged into the YAML before it is parsed, so an override is checked exactly like the
// same key written in the file (unknown keys and bad values are errors naming the key).
#include <string>

#include "env/env_config.h"

namespace imapsim::python {

// `scenario`: a .yaml/.yml scenario file, or a data file (WOMD JSON, TFRecord, CommonRoad, ...)
// that becomes `{scene: FILE}` (every agent log-replays unless the overrides assign
// controllers). `overrides_json`: a JSON object deep-merged into the YAML's mapping (objects
// merge key by key, any other value replaces); "" or "{}" for none.
EnvConfig load_config(const std::string& scenario, const std::string& overrides_json);

}  // namespace imapsim::python
