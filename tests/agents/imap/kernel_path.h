#pragma once
// For the tests of the fast step's AVX-512 kernels (avx512_switch.h): a scope on one path.
#include <gtest/gtest.h>

#include "agents/imap/avx512_switch.h"

namespace imapsim::imap::fast {

// Sets the process-wide path for the scope and restores it on exit.
class ScopedKernelPath {
 public:
  explicit ScopedKernelPath(bool avx512) : initial_(avx512_kernels_enabled()) { set_avx512_kernels_enabled(avx512); }
  ~ScopedKernelPath() { set_avx512_kernels_enabled(initial_); }
  ScopedKernelPath(const ScopedKernelPath&) = delete;
  ScopedKernelPath& operator=(const ScopedKernelPath&) = delete;

 private:
  bool initial_;
};

// In a test of the AVX-512 path: true when it runs here. On a CPU without AVX-512F it checks
// that the switch refuses to turn on, and the caller then skips (GTEST_SKIP must be in the test).
inline bool avx512_path_runs_here() {
  if (avx512_kernels_supported()) return true;
  ScopedKernelPath path(true);
  EXPECT_FALSE(avx512_kernels_enabled()) << "enabled on a CPU without AVX-512F";
  return false;
}

}  // namespace imapsim::imap::fast
