// The policy step's matrix products (agents/imap/fast_gemm.h) on both paths, against a
// double-precision reference: every remainder of the 6-row and 16-column blocking, strided
// operands, beta 0 / 1 / other; the AVX-512 path writes nothing outside its output block and
// gives a row the same bits whatever the batch it is computed in (on each side of gemm_nt's
// switch to its dot-product tiles).
#include "agents/imap/avx512_switch.h"
#include "tests/agents/imap/kernel_path.h"
#include "agents/imap/fast_gemm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace imapsim::imap::fast {
namespace {

struct Case {
  long m, n, k;
};

std::vector<float> random_vector(std::size_t size, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> v(size);
  for (auto& x : v) x = u(rng);
  return v;
}


constexpr float kSentinel = 12345.0f;

void check_case(const Case& c, bool transposed, float beta, std::mt19937& rng) {
  SCOPED_TRACE(::testing::Message() << c.m << " x " << c.n << " x " << c.k << (transposed ? " nt" : " nn")
                                    << " beta " << beta);
  // Operands inside wider row-major buffers, as the step's column blocks of a weight.
  const long lda = c.k + 3, ldb = transposed ? c.k + 2 : c.n + 5, ldc = c.n + 7;
  const long b_rows = transposed ? c.n : c.k;
  const auto a = random_vector(static_cast<std::size_t>(c.m * lda), rng);
  const auto b = random_vector(static_cast<std::size_t>(b_rows * ldb), rng);
  auto out = random_vector(static_cast<std::size_t>(c.m * ldc), rng);
  for (long i = 0; i < c.m; ++i)
    for (long j = c.n; j < ldc; ++j) out[i * ldc + j] = kSentinel;
  const auto before = out;
  if (transposed)
    gemm_nt(c.m, c.n, c.k, a.data(), lda, b.data(), ldb, beta, out.data(), ldc);
  else
    gemm_nn(c.m, c.n, c.k, a.data(), lda, b.data(), ldb, beta, out.data(), ldc);
  for (long i = 0; i < c.m; ++i) {
    for (long j = 0; j < c.n; ++j) {
      double ref = beta * static_cast<double>(before[i * ldc + j]);
      for (long p = 0; p < c.k; ++p)
        ref += static_cast<double>(a[i * lda + p]) * (transposed ? b[j * ldb + p] : b[p * ldb + j]);
      ASSERT_NEAR(out[i * ldc + j], ref, 1e-5 * (1.0 + c.k)) << "row " << i << " column " << j;
    }
    for (long j = c.n; j < ldc; ++j) ASSERT_EQ(out[i * ldc + j], kSentinel) << "row " << i << " wrote column " << j;
  }
}

std::vector<Case> cases() {
  std::vector<Case> all;
  for (long m : {1L, 3L, 5L, 6L, 7L, 13L, 16L, 17L, 48L, 53L, 100L})
    for (long n : {1L, 2L, 3L, 4L, 5L, 15L, 16L, 17L, 64L, 65L, 130L, 192L})
      for (long k : {1L, 5L, 11L, 16L, 17L, 33L, 64L, 128L, 143L}) all.push_back({m, n, k});
  return all;
}

void check_all(bool avx512) {
  ScopedKernelPath path(avx512);
  std::mt19937 rng(7);
  for (const auto& c : cases())
    for (bool transposed : {false, true})
      for (float beta : {0.0f, 1.0f, 0.5f}) check_case(c, transposed, beta, rng);
}

TEST(FastGemm, BlasPathMatchesTheReference) {
  check_all(false);
  EXPECT_FALSE(avx512_kernels_enabled() && !avx512_kernels_supported());
}

TEST(FastGemm, Avx512PathMatchesTheReferenceWhereTheCpuHasIt) {
  if (!avx512_path_runs_here()) GTEST_SKIP() << "this CPU has no AVX-512F: the kernel cannot run here (the BLAS path is tested above)";
  ScopedKernelPath path(true);
  ASSERT_TRUE(avx512_kernels_enabled());
  check_all(true);
}

// gemm_nn always runs the 6 x 64 kernel; so does gemm_nt on its transposed weight, except for
// products of at most 16 rows over an inner size of at least 128 (the dot-product tiles).
TEST(FastGemm, Avx512RowsDoNotDependOnTheBatch) {
  if (!avx512_path_runs_here()) GTEST_SKIP() << "this CPU has no AVX-512F";
  ScopedKernelPath path(true);
  std::mt19937 rng(11);
  const long m = 123, n = 70, k = 33, part = 53;
  const auto a = random_vector(static_cast<std::size_t>(m * k), rng);
  const auto w = random_vector(static_cast<std::size_t>(n * k), rng);
  std::vector<float> batch(static_cast<std::size_t>(m * n)), rows(static_cast<std::size_t>(part * n));
  gemm_nt(m, n, k, a.data(), k, w.data(), k, 0.0f, batch.data(), n);
  for (long first : {0L, 1L, 7L, m - part}) {
    gemm_nt(part, n, k, a.data() + first * k, k, w.data(), k, 0.0f, rows.data(), n);
    for (long i = 0; i < part; ++i)
      for (long j = 0; j < n; ++j)
        ASSERT_EQ(rows[i * n + j], batch[(first + i) * n + j]) << "gemm_nt row " << first + i << " column " << j;
  }
  // The dot-product tiles (at most 16 rows, an inner size of at least 128): a row gives the same
  // bits in a call of 16 rows as in one of 1 to 7, wherever the 4-row tiles fall.
  const long dot_k = 150;
  const auto dot_a = random_vector(static_cast<std::size_t>(16 * dot_k), rng);
  const auto dot_w = random_vector(static_cast<std::size_t>(n * dot_k), rng);
  std::vector<float> dot_batch(static_cast<std::size_t>(16 * n)), dot_rows(static_cast<std::size_t>(7 * n));
  gemm_nt(16, n, dot_k, dot_a.data(), dot_k, dot_w.data(), dot_k, 0.0f, dot_batch.data(), n);
  for (long first : {0L, 1L, 3L, 9L})
    for (long count : {1L, 2L, 5L, 7L}) {
      gemm_nt(count, n, dot_k, dot_a.data() + first * dot_k, dot_k, dot_w.data(), dot_k, 0.0f, dot_rows.data(), n);
      for (long i = 0; i < count; ++i)
        for (long j = 0; j < n; ++j)
          ASSERT_EQ(dot_rows[i * n + j], dot_batch[(first + i) * n + j]) << "dot-tile row " << first + i << " column " << j;
    }
  // b = w^T, row-major [k, n]: the same products through gemm_nn, one row at a time.
  std::vector<float> b(static_cast<std::size_t>(k * n)), nn_batch(static_cast<std::size_t>(m * n)),
      row(static_cast<std::size_t>(n));
  for (long j = 0; j < n; ++j)
    for (long p = 0; p < k; ++p) b[p * n + j] = w[j * k + p];
  gemm_nn(m, n, k, a.data(), k, b.data(), n, 0.0f, nn_batch.data(), n);
  for (long i = 0; i < m; ++i) {
    gemm_nn(1, n, k, a.data() + i * k, k, b.data(), n, 0.0f, row.data(), n);
    for (long j = 0; j < n; ++j) {
      ASSERT_EQ(row[j], nn_batch[i * n + j]) << "gemm_nn row " << i << " column " << j;
      ASSERT_EQ(row[j], batch[i * n + j]) << "gemm_nn and gemm_nt differ at row " << i << " column " << j;
    }
  }
}

}  // namespace
}  // namespace imapsim::imap::fast
