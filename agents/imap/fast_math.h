#pragma once
// Element-wise transcendentals of the inference-only policy step, in place on n contiguous
// floats: the GRU's gates, the policy head's tanh layers and the local MapAttention's geometry.
//
// Why not only ATen: LibTorch 1.13 runs its AVX2 kernels (Sleef, 8 floats at a time) unless
// ATEN_CPU_CAPABILITY=avx512 is set for the whole process, which would change the rounding of
// every op, training included (the shipped models' recorded runs reproduce bit for bit). Sleef's
// own AVX-512 entry points need libsleef-dev, which is not among the project's packages. So with
// the AVX-512 kernels on (avx512_switch.h) these run the single-precision Cephes approximations
// (expf, tanhf) 16 floats at a time in fast_math.cc: exp and tanh within 1.5 ulp of the exact
// values, sigmoid within 3 as ATen's (tests/agents/imap/fast_math_test.cc); otherwise ATen's
// in-place ops on a view of the buffer.
// NaN stays NaN; exp overflows to inf and underflows to 0 as std::exp.
namespace imapsim::imap::fast {

void exp_inplace(float* x, long n);
void tanh_inplace(float* x, long n);
void sigmoid_inplace(float* x, long n);  // 1 / (1 + exp(-x)), as ATen's sigmoid

}  // namespace imapsim::imap::fast
