#include "env/observation_kernels.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "env/core/error.h"

#if defined(__x86_64__) && defined(__GNUC__)
#define IMAPSIM_HAVE_AVX2_KERNELS 1
// GCC 12's AVX-512 intrinsics start from deliberately undefined registers (_mm512_undefined_*),
// which -Wmaybe-uninitialized reports at every inlined use; the pragma covers the header only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

namespace imapsim::observation_kernels {
namespace {

constexpr int kRowFloats = 4 + kTailFloats;

std::size_t append_keys_portable(const double* x, const double* y, int begin, int end, Vec2 p, float cutoff2,
                                 std::uint64_t* keys, std::size_t n) {
  constexpr int kChunk = 32;
  // Distances first, in a loop the compiler vectorises, then the keys (no branch per point: every
  // key is written, and n advances past those inside the cutoff).
  for (int i = begin; i < end; i += kChunk) {
    const int m = std::min(kChunk, end - i);
    float d2[kChunk];
    for (int j = 0; j < m; ++j) {
      const double dx = x[i + j] - p.x, dy = y[i + j] - p.y;
      d2[j] = static_cast<float>(dx * dx + dy * dy);
    }
    for (int j = 0; j < m; ++j) {
      keys[n] = pack_key(d2[j], static_cast<std::uint32_t>(i + j));
      n += d2[j] <= cutoff2;
    }
  }
  return n;
}

void write_rows_portable(const RoadPoint* points, const std::uint64_t* keys, std::size_t count, Vec2 origin_m,
                         double c, double s, float radius, const float (*tails)[kTailFloats], float* out) {
  // Two coordinates per vector: rel = (c dx + s dy, -s dx + c dy), the same for the direction.
  using V2d = double __attribute__((vector_size(16)));
  using V4f = float __attribute__((vector_size(16)));
  const V2d origin = {origin_m.x, origin_m.y}, cs = {c, -s}, sc = {s, c};
  const V4f lo = {-radius, -radius, -1.0f, -1.0f}, hi = {radius, radius, 1.0f, 1.0f};
  for (std::size_t n = 0; n < count; ++n) {
    const RoadPoint& q = points[static_cast<std::uint32_t>(keys[n])];
    V2d d, u;
    std::memcpy(&d, &q.p, sizeof d);
    std::memcpy(&u, &q.dir, sizeof u);
    d -= origin;
    const V2d rel = V2d{d[0], d[0]} * cs + V2d{d[1], d[1]} * sc;
    const V2d dir = V2d{u[0], u[0]} * cs + V2d{u[1], u[1]} * sc;
    V4f f = {static_cast<float>(rel[0]), static_cast<float>(rel[1]), static_cast<float>(dir[0]),
             static_cast<float>(dir[1])};
    f = f < lo ? lo : f;  // std::clamp's order of tests
    f = hi < f ? hi : f;
    float* row = out + n * kRowFloats;
    std::memcpy(row, &f, sizeof f);
    std::memcpy(row + 4, tails[q.type], sizeof(float) * kTailFloats);
  }
}

std::size_t copy_keys_if_portable(const std::uint64_t* keys, std::size_t n, Keep keep, std::uint64_t limit,
                                  std::uint64_t* out) {
  std::size_t m = 0;
  // Branchless (the test is as good as random): every key is written, m advances past the kept.
  if (keep == Keep::kAtLeast) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t k = keys[i];
      out[m] = k;
      m += k >= limit;
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t k = keys[i];
      out[m] = k;
      m += k <= limit;
    }
  }
  return m;
}

#ifdef IMAPSIM_HAVE_AVX2_KERNELS

// For each 4-bit mask of passing lanes, the 32-bit lanes that move the passing 64-bit keys to the
// front, in order.
constexpr std::array<std::array<int, 8>, 16> make_compaction_table() {
  std::array<std::array<int, 8>, 16> table{};
  for (int mask = 0; mask < 16; ++mask) {
    int out = 0;
    for (int lane = 0; lane < 4; ++lane)
      if (mask & (1 << lane)) table[mask][out++] = 2 * lane, table[mask][out++] = 2 * lane + 1;
    for (; out < 8; ++out) table[mask][out] = 0;
  }
  return table;
}
alignas(32) constexpr std::array<std::array<int, 8>, 16> kCompaction = make_compaction_table();

__attribute__((target("avx2"))) std::size_t append_keys_avx2(const double* x, const double* y,
                                                              const IndexRange* ranges, int count, Vec2 p,
                                                              float cutoff2, std::uint64_t* keys, std::size_t n) {
  const __m256d px = _mm256_set1_pd(p.x), py = _mm256_set1_pd(p.y);
  const __m128 cut = _mm_set1_ps(cutoff2);
  const __m128i lane = _mm_setr_epi32(0, 1, 2, 3);
  // Cells hold about 6 points: a range's last vector reads past its end and masks those lanes off
  // (no scalar tail, no branch on the length).
  constexpr int kLanesBelow[5] = {0, 1, 3, 7, 15};
  for (int r = 0; r < count; ++r) {
    const int end = ranges[r].end;
    for (int i = ranges[r].begin; i < end; i += 4) {
      const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(x + i), px);
      const __m256d dy = _mm256_sub_pd(_mm256_loadu_pd(y + i), py);
      // dx*dx + dy*dy in double, then rounded to float: what the portable loop computes.
      const __m128 d2 = _mm256_cvtpd_ps(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)));
      const int mask = _mm_movemask_ps(_mm_cmple_ps(d2, cut)) & kLanesBelow[std::min(4, end - i)];
      const __m128i index = _mm_add_epi32(_mm_set1_epi32(i), lane);
      const __m128i bits = _mm_castps_si128(d2);
      // Little-endian 64-bit keys: the index in the low half, the distance bits in the high one.
      const __m256i key = _mm256_set_m128i(_mm_unpackhi_epi32(index, bits), _mm_unpacklo_epi32(index, bits));
      const __m256i perm = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompaction[mask].data()));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(keys + n), _mm256_permutevar8x32_epi32(key, perm));
      n += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(mask)));
    }
  }
  return n;
}

__attribute__((target("avx2"))) std::size_t copy_keys_if_avx2(const std::uint64_t* keys, std::size_t n, Keep keep,
                                                               std::uint64_t limit, std::uint64_t* out) {
  // Keys below 2^63 compare as signed 64-bit integers (AVX2 has no unsigned compare).
  const __m256i lim = _mm256_set1_epi64x(static_cast<long long>(limit));
  constexpr int kLanesBelow[5] = {0, 1, 3, 7, 15};
  const bool at_least = keep == Keep::kAtLeast;
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; i += 4) {
    const __m256i k = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(keys + i));
    // at least: not (limit > k); at most: not (k > limit).
    const __m256i out_of_range = at_least ? _mm256_cmpgt_epi64(lim, k) : _mm256_cmpgt_epi64(k, lim);
    const int mask = ~_mm256_movemask_pd(_mm256_castsi256_pd(out_of_range)) &
                     kLanesBelow[std::min<std::size_t>(4, n - i)];
    const __m256i perm = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompaction[mask].data()));
    // Loaded before stored: in place, the store at m <= i overwrites only keys already read.
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + m), _mm256_permutevar8x32_epi32(k, perm));
    m += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(mask)));
  }
  return m;
}

__attribute__((target("avx2"))) void write_rows_avx2(const RoadPoint* points, const std::uint64_t* keys,
                                                      std::size_t count, Vec2 origin_m, double c, double s,
                                                      float radius, const float (*tails)[kTailFloats], float* out) {
  // One point per iteration as (x, y, ux, uy): v - (ox, oy, 0, 0) is (dx, dy, ux, uy) exactly, and
  // v * c + swap(v) * (s, -s, s, -s) is (c dx + s dy, c dy - s dx, ...), the portable loop's
  // products and sums (IEEE addition commutes).
  const __m256d origin = _mm256_setr_pd(origin_m.x, origin_m.y, 0.0, 0.0);
  const __m256d cc = _mm256_set1_pd(c), ss = _mm256_setr_pd(s, -s, s, -s);
  const __m128 lo = _mm_setr_ps(-radius, -radius, -1.0f, -1.0f), hi = _mm_setr_ps(radius, radius, 1.0f, 1.0f);
  static_assert(offsetof(RoadPoint, dir) == offsetof(RoadPoint, p) + 2 * sizeof(double));
  for (std::size_t n = 0; n < count; ++n) {
    const RoadPoint& q = points[static_cast<std::uint32_t>(keys[n])];
    const __m256d v = _mm256_sub_pd(_mm256_loadu_pd(&q.p.x), origin);
    const __m256d r = _mm256_add_pd(_mm256_mul_pd(v, cc), _mm256_mul_pd(_mm256_permute_pd(v, 0b0101), ss));
    // max(lo, f) is (lo > f ? lo : f) and min(hi, f) is (hi < f ? hi : f): std::clamp's tests.
    const __m128 f = _mm_min_ps(hi, _mm_max_ps(lo, _mm256_cvtpd_ps(r)));
    float* row = out + n * kRowFloats;
    _mm_storeu_ps(row, f);
    _mm256_storeu_ps(row + 4, _mm256_loadu_ps(tails[q.type]));
  }
}

#define IMAPSIM_AVX512 __attribute__((target("avx512f,avx512vl")))

IMAPSIM_AVX512 std::size_t append_keys_avx512(const double* x, const double* y, const IndexRange* ranges, int count,
                                              Vec2 p, float cutoff2, std::uint64_t* keys, std::size_t n) {
  const __m512d px = _mm512_set1_pd(p.x), py = _mm512_set1_pd(p.y);
  const __m256 cut = _mm256_set1_ps(cutoff2);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (int r = 0; r < count; ++r) {
    const int end = ranges[r].end;
    for (int i = ranges[r].begin; i < end; i += 8) {
      const __m512d dx = _mm512_sub_pd(_mm512_loadu_pd(x + i), px);
      const __m512d dy = _mm512_sub_pd(_mm512_loadu_pd(y + i), py);
      const __m256 d2 = _mm512_cvtpd_ps(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)));
      const auto tail = static_cast<__mmask8>((1u << std::min(8, end - i)) - 1u);
      const __mmask8 pass = _mm256_cmp_ps_mask(d2, cut, _CMP_LE_OQ) & tail;
      const __m512i index = _mm512_cvtepu32_epi64(_mm256_add_epi32(_mm256_set1_epi32(i), lane));
      const __m512i key =
          _mm512_or_si512(_mm512_slli_epi64(_mm512_cvtepu32_epi64(_mm256_castps_si256(d2)), 32), index);
      _mm512_storeu_si512(keys + n, _mm512_maskz_compress_epi64(pass, key));
      n += static_cast<std::size_t>(__builtin_popcount(pass));
    }
  }
  return n;
}

IMAPSIM_AVX512 std::size_t copy_keys_if_avx512(const std::uint64_t* keys, std::size_t n, Keep keep,
                                               std::uint64_t limit, std::uint64_t* out) {
  const __m512i lim = _mm512_set1_epi64(static_cast<long long>(limit));
  const bool at_least = keep == Keep::kAtLeast;
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; i += 8) {
    const __m512i k = _mm512_loadu_si512(keys + i);
    const auto tail = static_cast<__mmask8>((1u << std::min<std::size_t>(8, n - i)) - 1u);
    const __mmask8 pass = (at_least ? _mm512_cmpge_epu64_mask(k, lim) : _mm512_cmple_epu64_mask(k, lim)) & tail;
    // Loaded before stored: in place, the store at m <= i overwrites only keys already read.
    _mm512_storeu_si512(out + m, _mm512_maskz_compress_epi64(pass, k));
    m += static_cast<std::size_t>(__builtin_popcount(pass));
  }
  return m;
}

#endif

}  // namespace

bool cpu_runs(Isa isa) {
  switch (isa) {
    case Isa::kPortable: return true;
#ifdef IMAPSIM_HAVE_AVX2_KERNELS
    case Isa::kAvx2: {
      static const bool avx2 = __builtin_cpu_supports("avx2");
      return avx2;
    }
    case Isa::kAvx512: {
      // The AVX-512 kernels also run the AVX2 row writer.
      static const bool avx512 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("avx512f") &&
                                 __builtin_cpu_supports("avx512vl");
      return avx512;
    }
#else
    default: return false;
#endif
  }
  return false;
}

Isa default_isa() {
  static const Isa chosen = [] {
    if (const char* want = std::getenv("IMAPSIM_KERNELS"); want && *want) {
      for (Isa isa : {Isa::kPortable, Isa::kAvx2, Isa::kAvx512}) {
        if (std::string_view(want) != isa_name(isa)) continue;
        IMAPSIM_CHECK(cpu_runs(isa), "IMAPSIM_KERNELS=", want, ": this CPU does not run these kernels");
        return isa;
      }
      IMAPSIM_FAIL("IMAPSIM_KERNELS=", want, ": unknown kernels (portable, avx2 or avx512)");
    }
    // AVX-512 is opt-in: on the project's machine (a Xeon with AVX-512) it measured no faster than
    // AVX2 on the step with observations (within +-5%, either way by scene size).
    return cpu_runs(Isa::kAvx2) ? Isa::kAvx2 : Isa::kPortable;
  }();
  return chosen;
}

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::kPortable: return "portable";
    case Isa::kAvx2: return "avx2";
    case Isa::kAvx512: return "avx512";
  }
  return "?";
}

std::size_t append_keys_within(Isa isa, const double* xs, const double* ys, const IndexRange* ranges, int count,
                               Vec2 p, float cutoff2, std::uint64_t* keys, std::size_t n) {
#ifdef IMAPSIM_HAVE_AVX2_KERNELS
  if (isa == Isa::kAvx512) return append_keys_avx512(xs, ys, ranges, count, p, cutoff2, keys, n);
  if (isa == Isa::kAvx2) return append_keys_avx2(xs, ys, ranges, count, p, cutoff2, keys, n);
#endif
  (void)isa;
  for (int r = 0; r < count; ++r) n = append_keys_portable(xs, ys, ranges[r].begin, ranges[r].end, p, cutoff2, keys, n);
  return n;
}

std::size_t copy_keys_if(Isa isa, const std::uint64_t* keys, std::size_t n, Keep keep, std::uint64_t limit,
                         std::uint64_t* out) {
#ifdef IMAPSIM_HAVE_AVX2_KERNELS
  if (isa == Isa::kAvx512) return copy_keys_if_avx512(keys, n, keep, limit, out);
  if (isa == Isa::kAvx2) return copy_keys_if_avx2(keys, n, keep, limit, out);
#endif
  (void)isa;
  return copy_keys_if_portable(keys, n, keep, limit, out);
}

void write_road_rows(Isa isa, const RoadPoint* points, const std::uint64_t* keys, std::size_t count, Vec2 origin,
                     double c, double s, float radius, const float (*tails)[kTailFloats], float* out) {
#ifdef IMAPSIM_HAVE_AVX2_KERNELS
  if (isa == Isa::kAvx2 || isa == Isa::kAvx512)
    return write_rows_avx2(points, keys, count, origin, c, s, radius, tails, out);
#endif
  (void)isa;
  write_rows_portable(points, keys, count, origin, c, s, radius, tails, out);
}

}  // namespace imapsim::observation_kernels
