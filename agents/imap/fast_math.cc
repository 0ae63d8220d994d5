#include "agents/imap/fast_math.h"

#include <immintrin.h>

#include <torch/torch.h>

#include "agents/imap/avx512_switch.h"

// GCC 12's AVX-512 intrinsics pass _mm512_undefined_ps() as the unused merge operand of min,
// max, roundscale and scalef, which -Wmaybe-uninitialized reports at every inlining (GCC bug
// 105593); nothing here reads an undefined lane.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace imapsim::imap::fast {

namespace {

// e^x: x = k ln2 + r with |r| <= ln2 / 2 (Cody-Waite, ln2 in two parts), e^r by Cephes' expf
// polynomial, then 2^k by scalef (which also gives the denormals, 0 and inf at the ends).
__attribute__((target("avx512f"))) inline __m512 exp16(__m512 x) {
  const __m512 xc = _mm512_min_ps(_mm512_max_ps(x, _mm512_set1_ps(-104.0f)), _mm512_set1_ps(89.0f));
  const __m512 k = _mm512_roundscale_ps(_mm512_mul_ps(xc, _mm512_set1_ps(1.44269504088896341f)),
                                        _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m512 r = _mm512_fnmadd_ps(k, _mm512_set1_ps(0.693359375f), xc);
  r = _mm512_fnmadd_ps(k, _mm512_set1_ps(-2.12194440e-4f), r);
  __m512 p = _mm512_set1_ps(1.9875691500e-4f);
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.3981999507e-3f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(8.3334519073e-3f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(4.1665795894e-2f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.6666665459e-1f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(5.0000001201e-1f));
  const __m512 y = _mm512_add_ps(_mm512_fmadd_ps(p, _mm512_mul_ps(r, r), r), _mm512_set1_ps(1.0f));
  return _mm512_scalef_ps(y, k);
}

// tanh: Cephes' tanhf, an odd polynomial below |x| = 0.625 and 1 - 2 / (e^{2|x|} + 1) above
// (|x| capped at 10: tanh rounds to 1 from 9.01 on), with the sign of x.
__attribute__((target("avx512f"))) inline __m512 tanh16(__m512 x) {
  const __m512 sign = _mm512_castsi512_ps(_mm512_set1_epi32(static_cast<int>(0x80000000u)));
  const __m512 ax = _mm512_castsi512_ps(_mm512_andnot_si512(_mm512_castps_si512(sign), _mm512_castps_si512(x)));
  const __m512 z = _mm512_mul_ps(x, x);
  __m512 p = _mm512_set1_ps(-5.70498872745e-3f);
  p = _mm512_fmadd_ps(p, z, _mm512_set1_ps(2.06390887954e-2f));
  p = _mm512_fmadd_ps(p, z, _mm512_set1_ps(-5.37397155531e-2f));
  p = _mm512_fmadd_ps(p, z, _mm512_set1_ps(1.33314422036e-1f));
  p = _mm512_fmadd_ps(p, z, _mm512_set1_ps(-3.33332819422e-1f));
  const __m512 small = _mm512_fmadd_ps(_mm512_mul_ps(p, z), x, x);
  const __m512 e = exp16(_mm512_add_ps(_mm512_min_ps(ax, _mm512_set1_ps(10.0f)), _mm512_min_ps(ax, _mm512_set1_ps(10.0f))));
  const __m512 large_abs = _mm512_sub_ps(_mm512_set1_ps(1.0f), _mm512_div_ps(_mm512_set1_ps(2.0f), _mm512_add_ps(e, _mm512_set1_ps(1.0f))));
  // (integer and/or: the float ones need AVX-512DQ)
  const __m512 large = _mm512_castsi512_ps(_mm512_or_si512(
      _mm512_castps_si512(large_abs), _mm512_and_si512(_mm512_castps_si512(x), _mm512_castps_si512(sign))));
  return _mm512_mask_blend_ps(_mm512_cmp_ps_mask(ax, _mm512_set1_ps(0.625f), _CMP_LT_OQ), large, small);
}

__attribute__((target("avx512f"))) inline __m512 sigmoid16(__m512 x) {
  const __m512 one = _mm512_set1_ps(1.0f);
  return _mm512_div_ps(one, _mm512_add_ps(one, exp16(_mm512_sub_ps(_mm512_setzero_ps(), x))));
}

// f over x[0, n) in registers of 16, the last one masked; NaN inputs come back as they were.
template <__m512 (*F)(__m512)>
__attribute__((target("avx512f"))) void apply16(float* x, long n) {
  for (long i = 0; i < n; i += 16) {
    const long left = n - i;
    const auto m = static_cast<__mmask16>(left >= 16 ? 0xFFFF : (1u << left) - 1u);
    const __m512 v = _mm512_maskz_loadu_ps(m, x + i);
    const __m512 y = _mm512_mask_mov_ps(F(v), _mm512_cmp_ps_mask(v, v, _CMP_UNORD_Q), v);
    _mm512_mask_storeu_ps(x + i, m, y);
  }
}

torch::Tensor view(float* x, long n) { return torch::from_blob(x, {n}); }

}  // namespace

void exp_inplace(float* x, long n) {
  if (n <= 0) return;
  if (avx512_kernels_enabled()) return apply16<exp16>(x, n);
  view(x, n).exp_();
}

void tanh_inplace(float* x, long n) {
  if (n <= 0) return;
  if (avx512_kernels_enabled()) return apply16<tanh16>(x, n);
  view(x, n).tanh_();
}

void sigmoid_inplace(float* x, long n) {
  if (n <= 0) return;
  if (avx512_kernels_enabled()) return apply16<sigmoid16>(x, n);
  view(x, n).sigmoid_();
}

}  // namespace imapsim::imap::fast
