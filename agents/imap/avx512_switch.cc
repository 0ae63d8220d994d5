#include "agents/imap/avx512_switch.h"

#include <atomic>
#include <cstdlib>
#include <string_view>

namespace imapsim::imap::fast {

namespace {

bool cpu_has_avx512f() {
  static const bool has = __builtin_cpu_supports("avx512f");
  return has;
}

bool portable_requested() {
  const char* v = std::getenv("IMAPSIM_FAST_KERNELS");
  return v && std::string_view(v) == "portable";
}

std::atomic<bool>& enabled_flag() {
  static std::atomic<bool> enabled{cpu_has_avx512f() && !portable_requested()};
  return enabled;
}

}  // namespace

bool avx512_kernels_supported() { return cpu_has_avx512f(); }
void set_avx512_kernels_enabled(bool enabled) { enabled_flag().store(enabled && cpu_has_avx512f()); }
bool avx512_kernels_enabled() { return enabled_flag().load(std::memory_order_relaxed); }

}  // namespace imapsim::imap::fast
