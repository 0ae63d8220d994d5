#pragma once
// The matrix products of the inference-only policy step (fast_step.cc, fast_step_local.cc):
// row-major single-precision GEMMs with the step's shapes (a few hundred to a few thousand rows,
// 2 to 192 columns, inner sizes 5 to 192).
//
// Why not only BLAS: Debian 12's OpenBLAS (0.3.21) runs its AVX2 kernels on processors it does
// not know, and on some machines OPENBLAS_CORETYPE pins them there on purpose (its AVX-512
// kernels of that release compute wrong results or crash on some processors). On the 2-core
// AVX-512 development VM that is 110 GFLOP/s against about 200 for an AVX-512 kernel, and the
// GEMMs are half of the policy step. So on a CPU with AVX-512F these products run in the
// register-blocked kernel of fast_gemm.cc (selected at run time, one code path per machine;
// gemm_nt transposes its weight in registers first, except for products of at most 16 rows over
// an inner size of at least 128, which take dot-product tiles that read the weight as it is);
// elsewhere, or with IMAPSIM_FAST_KERNELS=portable (avx512_switch.h), they call cblas_sgemm.
//
// Exactness: each output is the product's sum over k in ascending order in one FMA chain,
// then added to beta * C (as BLAS's C = alpha A B + beta C with alpha 1); in the dot-product
// tiles, 16 such chains over k = l mod 16, summed by a fixed tree. In both kernels the
// result of a row depends only on that row's inputs, not on how many rows the call has; which
// path a gemm_nt call takes depends on its row count, so a step is deterministic for a given
// machine, batch and thread count (as it was with BLAS alone).
namespace imapsim::imap::fast {

// c[m, n] = a[m, k] w^T + beta c, with w row-major [n, k] (rows ldw floats apart): a linear
// layer's weight used in place.
void gemm_nt(long m, long n, long k, const float* a, long lda, const float* w, long ldw, float beta, float* c,
             long ldc);
// wt (row-major [k, n], dense) = w^T for w row-major [n, k] with rows ldw floats apart: what
// gemm_nt does to its weight before the kernel, for a caller that keeps the copy (exact moves).
void transpose(const float* w, long ldw, long n, long k, float* wt);
// c[m, n] = a[m, k] b + beta c, with b row-major [k, n] (rows ldb floats apart).
void gemm_nn(long m, long n, long k, const float* a, long lda, const float* b, long ldb, float beta, float* c,
             long ldc);

}  // namespace imapsim::imap::fast
