#include "env/core/error.h"

namespace imapsim::detail {

void fail_check(const char* condition, const char* file, int line, const std::string& message) {
  std::ostringstream out;
  out << "internal check failed: " << condition << " at " << file << ":" << line;
  if (!message.empty()) out << ": " << message;
  throw ContractError(out.str());
}

}  // namespace imapsim::detail
