#pragma once
// Prints episode metrics as a table and writes them as JSON (NaN -> null).
#include <iosfwd>
#include <string>

#include "env/metrics.h"

namespace imapsim::apps {

void print_metrics_table(std::ostream& out, const EpisodeMetrics& m);
std::string metrics_json(const EpisodeMetrics& m, int indent = 2);

}  // namespace imapsim::apps
