// `imapsim eval`: placeholder while it is being written this session (replaced before the stop).
#include "apps/commands.h"
#include "env/core/error.h"

namespace imapsim::apps {

Handler register_eval(CLI::App& sub) {
  sub.allow_extras();
  return []() -> int { IMAPSIM_FAIL("imapsim eval is not implemented yet"); };
}

}  // namespace imapsim::apps
