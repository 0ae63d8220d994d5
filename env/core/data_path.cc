#include "env/core/data_path.h"

#include <cstdlib>

namespace imapsim {

namespace fs = std::filesystem;

fs::path data_root() {
  if (const char* env = std::getenv("IMAPSIM_DATA"); env && *env) return env;
  return fs::current_path() / ".." / "shared" / "data";
}

fs::path resolve_data_path(const std::string& spec, const fs::path& base_dir) {
  static const std::string kDataVar = "$IMAPSIM_DATA/";
  if (spec.rfind(kDataVar, 0) == 0) return data_root() / spec.substr(kDataVar.size());
  const fs::path p(spec);
  return p.is_absolute() || base_dir.empty() ? p : base_dir / p;
}

}  // namespace imapsim
