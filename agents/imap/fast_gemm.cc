#include "agents/imap/fast_gemm.h"

#include "agents/imap/avx512_switch.h"

#include <cblas.h>
#include <immintrin.h>

#include <algorithm>
#include <vector>

namespace imapsim::imap::fast {

namespace {

// GCC 12's shuffle and unpack intrinsics pass _mm512_undefined_ps() as their unused merge source,
// which -W(maybe-)uninitialized reports at every use: a false positive of the header.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// gemm_nt's dot-product tiles take products of at most 16 rows over an inner size of at least
// 128 (measured on the 2-core AVX-512 VM with BM_FastGemm: 8 x 576 x 192 in 12 us against 24 us
// transposed; at 40 rows, or an inner size of 64, the transposed product wins).
constexpr long kMaxDotRows = 16;
constexpr long kMinDotInner = 128;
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

// w (row-major [n, k], rows ldw apart) -> wt (row-major [k, n]): 16 x 16 blocks transposed in
// registers (two interleaving levels within 128-bit lanes, two across them), the strips past the
// last whole block element by element. Only moves: the values are copied exactly.
__attribute__((target("avx512f"))) void transpose_into(const float* w, long ldw, long n, long k, float* wt) {
  const long n16 = n / kLanes * kLanes, k16 = k / kLanes * kLanes;
  for (long j0 = 0; j0 < n16; j0 += kLanes)
    for (long p0 = 0; p0 < k16; p0 += kLanes) {
      __m512 r[kLanes], t[kLanes];
#pragma GCC unroll 16
      for (int i = 0; i < kLanes; ++i) r[i] = _mm512_loadu_ps(w + (j0 + i) * ldw + p0);
#pragma GCC unroll 8
      for (int i = 0; i < kLanes; i += 2) {
        t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
        t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
      }
#pragma GCC unroll 4
      for (int i = 0; i < kLanes; i += 4) {
        r[i] = _mm512_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(1, 0, 1, 0));
        r[i + 1] = _mm512_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(3, 2, 3, 2));
        r[i + 2] = _mm512_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(1, 0, 1, 0));
        r[i + 3] = _mm512_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(3, 2, 3, 2));
      }
#pragma GCC unroll 2
      for (int h = 0; h < kLanes; h += 8)
#pragma GCC unroll 4
        for (int i = 0; i < 4; ++i) {
          t[h + i] = _mm512_shuffle_f32x4(r[h + i], r[h + i + 4], 0x88);
          t[h + i + 4] = _mm512_shuffle_f32x4(r[h + i], r[h + i + 4], 0xDD);
        }
#pragma GCC unroll 8
      for (int i = 0; i < 8; ++i) {
        r[i] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0x88);
        r[i + 8] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0xDD);
      }
#pragma GCC unroll 16
      for (int i = 0; i < kLanes; ++i) _mm512_storeu_ps(wt + (p0 + i) * n + j0, r[i]);
    }
  for (long j = 0; j < n; ++j)
    for (long p = j < n16 ? k16 : 0; p < k; ++p) wt[p * n + j] = w[j * ldw + p];
}

// Products with few rows, c = a w^T + beta c with w row-major [n, k], without repacking w:
// each output is a dot product of two contiguous rows, so tiles of 4 rows x 4 columns keep 16
// accumulators whose lanes run along k (lane l sums the products p = l, l + 16, ... in order;
// the k tail is a masked load of zeros), and one transposing reduction tree turns them into the
// 16 outputs, each lane's value in the same fixed order. Rows and columns past the block's end
// reuse its last row or column and are not stored, so an output's bits depend only on its own
// row of a and row of w, never on where the tile falls.
constexpr long kDotTile = 4;

// The 16 accumulators acc[4 c + r] (tile row r, column c) -> one register, lane 4 r + c holding
// the sum of acc[4 c + r]'s lanes: two halves, then two quarters, then pairs and single lanes,
// each level adding two shuffles of a pair of registers.
__attribute__((target("avx512f"), always_inline)) inline __m512 reduce_tile(const __m512* acc) {
  __m512 x[8], z[4], u[2];
  for (int i = 0; i < 8; ++i)
    x[i] = _mm512_add_ps(_mm512_shuffle_f32x4(acc[2 * i], acc[2 * i + 1], 0x44),
                         _mm512_shuffle_f32x4(acc[2 * i], acc[2 * i + 1], 0xEE));
  for (int i = 0; i < 4; ++i)
    z[i] = _mm512_add_ps(_mm512_shuffle_f32x4(x[2 * i], x[2 * i + 1], 0x88),
                         _mm512_shuffle_f32x4(x[2 * i], x[2 * i + 1], 0xDD));
  for (int i = 0; i < 2; ++i)
    u[i] = _mm512_add_ps(_mm512_shuffle_ps(z[2 * i], z[2 * i + 1], 0x44), _mm512_shuffle_ps(z[2 * i], z[2 * i + 1], 0xEE));
  return _mm512_add_ps(_mm512_shuffle_ps(u[0], u[1], 0x88), _mm512_shuffle_ps(u[0], u[1], 0xDD));
}

// acc[4 c + r] += a_rows[r][p .. p + 16) * w_rows[c][p .. p + 16), lane by lane; kTail: only the
// lanes in `tail` are loaded (the rest are zeros).
template <bool kTail>
__attribute__((target("avx512f"), always_inline)) inline void dot_chunk(__m512* acc, const float* const* a_rows,
                                                                        const float* const* w_rows, long p,
                                                                        __mmask16 tail) {
  __m512 av[kDotTile], wv[kDotTile];
#pragma GCC unroll 4
  for (int r = 0; r < kDotTile; ++r)
    av[r] = kTail ? _mm512_maskz_loadu_ps(tail, a_rows[r] + p) : _mm512_loadu_ps(a_rows[r] + p);
#pragma GCC unroll 4
  for (int j = 0; j < kDotTile; ++j)
    wv[j] = kTail ? _mm512_maskz_loadu_ps(tail, w_rows[j] + p) : _mm512_loadu_ps(w_rows[j] + p);
#pragma GCC unroll 4
  for (int j = 0; j < kDotTile; ++j)
#pragma GCC unroll 4
    for (int r = 0; r < kDotTile; ++r) acc[kDotTile * j + r] = _mm512_fmadd_ps(av[r], wv[j], acc[kDotTile * j + r]);
}

__attribute__((target("avx512f"))) void dot_tile(long k, const float* const* a_rows, const float* const* w_rows,
                                                 long rows, long cols, float beta, float* c, long ldc) {
  __m512 acc[kDotTile * kDotTile];
#pragma GCC unroll 16
  for (int q = 0; q < kDotTile * kDotTile; ++q) acc[q] = _mm512_setzero_ps();
  long p = 0;
  for (; p + kLanes <= k; p += kLanes) dot_chunk<false>(acc, a_rows, w_rows, p, 0);
  if (p < k) dot_chunk<true>(acc, a_rows, w_rows, p, static_cast<__mmask16>((1u << (k - p)) - 1u));
  alignas(64) float out[kDotTile * kDotTile];
  _mm512_store_ps(out, reduce_tile(acc));
  if (cols == kDotTile) {
    const __m128 vbeta = _mm_set1_ps(beta);
    for (long r = 0; r < rows; ++r) {
      float* dst = c + r * ldc;
      __m128 v = _mm_load_ps(out + kDotTile * r);
      if (beta == 1.0f) {
        v = _mm_add_ps(_mm_loadu_ps(dst), v);
      } else if (beta != 0.0f) {
        v = _mm_add_ps(_mm_mul_ps(vbeta, _mm_loadu_ps(dst)), v);
      }
      _mm_storeu_ps(dst, v);
    }
    return;
  }
  for (long r = 0; r < rows; ++r)
    for (long j = 0; j < cols; ++j) {
      float& dst = c[r * ldc + j];
      const float v = out[kDotTile * r + j];
      dst = beta == 0.0f ? v : beta == 1.0f ? dst + v : beta * dst + v;
    }
}

void avx512_gemm_nt_dot(long m, long n, long k, const float* a, long lda, const float* w, long ldw, float beta,
                        float* c, long ldc) {
  // Column tiles outside: four rows of w (at most 3 KB here) stay in L1 while every row tile of a
  // (a few KB) passes over them, so w is read from memory once.
  for (long j0 = 0; j0 < n; j0 += kDotTile) {
    const long cols = std::min(kDotTile, n - j0);
    const float* w_rows[kDotTile];
    for (long j = 0; j < kDotTile; ++j) w_rows[j] = w + (j0 + std::min(j, cols - 1)) * ldw;
    for (long i0 = 0; i0 < m; i0 += kDotTile) {
      const long rows = std::min(kDotTile, m - i0);
      const float* a_rows[kDotTile];
      for (long r = 0; r < kDotTile; ++r) a_rows[r] = a + (i0 + std::min(r, rows - 1)) * lda;
      dot_tile(k, a_rows, w_rows, rows, cols, beta, c + i0 * ldc + j0, ldc);
    }
  }
}

#pragma GCC diagnostic pop

}  // namespace

void gemm_nn(long m, long n, long k, const float* a, long lda, const float* b, long ldb, float beta, float* c,
             long ldc) {
  if (m <= 0 || n <= 0) return;
  if (avx512_kernels_enabled()) return avx512_gemm_nn(m, n, k, a, lda, b, ldb, beta, c, ldc);
  cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, static_cast<int>(m), static_cast<int>(n),
              static_cast<int>(k), 1.0f, a, static_cast<int>(lda), b, static_cast<int>(ldb), beta, c,
              static_cast<int>(ldc));
}

void transpose(const float* w, long ldw, long n, long k, float* wt) {
  if (avx512_kernels_enabled()) return transpose_into(w, ldw, n, k, wt);
  for (long j = 0; j < n; ++j)
    for (long p = 0; p < k; ++p) wt[p * n + j] = w[j * ldw + p];
}

void gemm_nt(long m, long n, long k, const float* a, long lda, const float* w, long ldw, float beta, float* c,
             long ldc) {
  if (m <= 0 || n <= 0) return;
  if (!avx512_kernels_enabled()) {
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, static_cast<int>(m), static_cast<int>(n),
                static_cast<int>(k), 1.0f, a, static_cast<int>(lda), w, static_cast<int>(ldw), beta, c,
                static_cast<int>(ldc));
    return;
  }
  // A few rows over a long inner size (IBR-MPC's one-scene batches through the 192-wide layers):
  // transposing w would cost more than the whole product, so the dot-product tiles read it as it is.
  if (m <= kMaxDotRows && k >= kMinDotInner) return avx512_gemm_nt_dot(m, n, k, a, lda, w, ldw, beta, c, ldc);
  // w^T into the calling thread's buffer, [k, n]: read on every call, as the fast step reads its
  // weights (no copy outlives the call). Its cost, k n moves, is 1/m of the product's.
  thread_local std::vector<float> wt;
  if (wt.size() < static_cast<std::size_t>(k * n)) wt.resize(static_cast<std::size_t>(k * n));
  transpose_into(w, ldw, n, k, wt.data());
  avx512_gemm_nn(m, n, k, a, lda, wt.data(), n, beta, c, ldc);
}

}  // namespace imapsim::imap::fast
