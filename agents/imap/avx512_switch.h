#pragma once
// Whether the fast step's AVX-512 kernels run: the GEMM of fast_gemm.h and the vector math of
// fast_math.h. On by default on a CPU with AVX-512F; off elsewhere, or with
// IMAPSIM_FAST_KERNELS=portable in the environment, and then those calls go to BLAS and to
// ATen's kernels. (The loops that fast_step.cc and fast_step_local.cc build twice with
// target_clones pick their clone at load time and do not follow this switch.)
namespace imapsim::imap::fast {

bool avx512_kernels_supported();
// Process-wide, for the policy benchmark's before/after and the tests, which compare both paths.
// true on a CPU without AVX-512F has no effect.
void set_avx512_kernels_enabled(bool enabled);
bool avx512_kernels_enabled();

}  // namespace imapsim::imap::fast
