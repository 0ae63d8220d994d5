#include "agents/imap/fast_gemm.h"

#include "agents/imap/avx512_switch.h"

#include <cblas.h>
#include <immintrin.h>

#include <algorithm>
#include <vector>

namespace imapsim::imap::fast {

namespace {

constexpr long kMinRowsToRepack = 48;
constexpr long kLanes = 16;     // floats per 512-bit register
constexpr long kRowBlock = 6;   // rows of one micro-tile
constexpr long kColChunks = 4;  // registers of columns of one micro-tile: 6 x 64 outputs in 24
                                // accumulators, with 4 for the b row and 1 for the broadcast

// One micro-tile: rows [0, R) x columns [0, 16 C) of c (the last register masked by `tail`),
// summed over k in order, from a (row-major, lda) and b (row-major [k, >= 16 C], ldb).
// The functions carry the target attribute (not the file a compile flag), so nothing else of
// this translation unit, and nothing it shares with others, is built for AVX-512.
template <int R, int C>
__attribute__((target("avx512f"))) void micro_tile(long k, const float* a, long lda, const float* b, long ldb,
                                                   float beta, float* c, long ldc, __mmask16 tail) {
  __m512 acc[R][C];
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 4
    for (int j = 0; j < C; ++j) acc[r][j] = _mm512_setzero_ps();
  for (long p = 0; p < k; ++p) {
    __m512 bv[C];
#pragma GCC unroll 4
    for (int j = 0; j < C; ++j)
      bv[j] = j + 1 < C ? _mm512_loadu_ps(b + p * ldb + j * kLanes) : _mm512_maskz_loadu_ps(tail, b + p * ldb + j * kLanes);
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
      const __m512 av = _mm512_set1_ps(a[r * lda + p]);
#pragma GCC unroll 4
      for (int j = 0; j < C; ++j) acc[r][j] = _mm512_fmadd_ps(av, bv[j], acc[r][j]);
    }
  }
  const __m512 vbeta = _mm512_set1_ps(beta);
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 4
    for (int j = 0; j < C; ++j) {
      float* dst = c + r * ldc + j * kLanes;
      const __mmask16 m = j + 1 < C ? static_cast<__mmask16>(0xFFFF) : tail;
      __m512 v = acc[r][j];
      if (beta == 1.0f) {
        v = _mm512_add_ps(_mm512_maskz_loadu_ps(m, dst), v);
      } else if (beta != 0.0f) {
        v = _mm512_add_ps(_mm512_mul_ps(vbeta, _mm512_maskz_loadu_ps(m, dst)), v);
      }
      _mm512_mask_storeu_ps(dst, m, v);
    }
}

using TileFn = void (*)(long, const float*, long, const float*, long, float, float*, long, __mmask16);

template <int R>
constexpr TileFn tile_for_chunks(long chunks) {
  return chunks == 1 ? micro_tile<R, 1> : chunks == 2 ? micro_tile<R, 2> : chunks == 3 ? micro_tile<R, 3>
                                                                                       : micro_tile<R, 4>;
}

TileFn tile(long rows, long chunks) {
  switch (rows) {
    case 1: return tile_for_chunks<1>(chunks);
    case 2: return tile_for_chunks<2>(chunks);
    case 3: return tile_for_chunks<3>(chunks);
    case 4: return tile_for_chunks<4>(chunks);
    case 5: return tile_for_chunks<5>(chunks);
    default: return tile_for_chunks<6>(chunks);
  }
}

// c = a b + beta c with b row-major [k, n]: column panels of 64, each swept by row blocks of 6
// (a panel of b, k x 64 floats, stays in L1/L2 while the rows pass over it).
void avx512_gemm_nn(long m, long n, long k, const float* a, long lda, const float* b, long ldb, float beta, float* c,
                    long ldc) {
  constexpr long kPanel = kLanes * kColChunks;
  for (long n0 = 0; n0 < n; n0 += kPanel) {
    const long cols = std::min(kPanel, n - n0);
    const long chunks = (cols + kLanes - 1) / kLanes;
    const long rem = cols - (chunks - 1) * kLanes;
    const auto tail = static_cast<__mmask16>(rem == kLanes ? 0xFFFF : (1u << rem) - 1u);
    const TileFn full = tile(kRowBlock, chunks);
    long i = 0;
    for (; i + kRowBlock <= m; i += kRowBlock) full(k, a + i * lda, lda, b + n0, ldb, beta, c + i * ldc + n0, ldc, tail);
    if (i < m) tile(m - i, chunks)(k, a + i * lda, lda, b + n0, ldb, beta, c + i * ldc + n0, ldc, tail);
  }
}

}  // namespace

void gemm_nn(long m, long n, long k, const float* a, long lda, const float* b, long ldb, float beta, float* c,
             long ldc) {
  if (m <= 0 || n <= 0) return;
  if (avx512_kernels_enabled()) return avx512_gemm_nn(m, n, k, a, lda, b, ldb, beta, c, ldc);
  cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, static_cast<int>(m), static_cast<int>(n),
              static_cast<int>(k), 1.0f, a, static_cast<int>(lda), b, static_cast<int>(ldb), beta, c,
              static_cast<int>(ldc));
}

void gemm_nt(long m, long n, long k, const float* a, long lda, const float* w, long ldw, float beta, float* c,
             long ldc) {
  if (m <= 0 || n <= 0) return;
  // Repacking w costs about as much as 48 rows of the product gain from the kernel: fewer rows
  // (IBR-MPC's batches of one or two scenes) stay on BLAS, which reads w as it is.
  if (!avx512_kernels_enabled() || m < kMinRowsToRepack) {
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, static_cast<int>(m), static_cast<int>(n),
                static_cast<int>(k), 1.0f, a, static_cast<int>(lda), w, static_cast<int>(ldw), beta, c,
                static_cast<int>(ldc));
    return;
  }
  // w^T into the calling thread's buffer, [k, n]: read on every call, as the fast step reads its
  // weights (no copy outlives the call). Its cost, k n moves, is 1/m of the product's.
  thread_local std::vector<float> wt;
  if (wt.size() < static_cast<std::size_t>(k * n)) wt.resize(static_cast<std::size_t>(k * n));
  for (long j = 0; j < n; ++j)
    for (long p = 0; p < k; ++p) wt[p * n + j] = w[j * ldw + p];
  avx512_gemm_nn(m, n, k, a, lda, wt.data(), n, beta, c, ldc);
}

}  // namespace imapsim::imap::fast
