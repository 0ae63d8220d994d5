// `imapsim bench`: placeholder while it is being written this session (replaced before the stop).
#include "apps/commands.h"
#include "env/core/error.h"

namespace imapsim::apps {

Handler register_bench(CLI::App& sub) {
  sub.allow_extras();
  return []() -> int { IMAPSIM_FAIL("imapsim bench is not implemented yet"); };
}

}  // namespace imapsim::apps
