#pragma once
// The inner loops of the road part of an observation, in a portable version and, on x86-64, AVX2
// and AVX-512 ones chosen at run time (the build targets plain x86-64; these loops are what most
// of an observation's time goes to: about 9 of its 12 us on a WOMD scene with 1000 road points).
// AVX-512 (opt-in, see default_isa) widens the scan and the key compactions (a grid cell holds
// about 6 points: one 8-lane vector) and writes rows as AVX2 does.
// All versions do the same IEEE double operations in the same order (no FMA, the same roundings
// to float), so they give bit-identical results; tests compare them.
//
// Hand-written intrinsics rather than a library: the loops are a stream compaction of packed
// (distance, index) keys and an AoS rotation into 48-byte rows, which Eigen's and the standard
// library's vector code do not express, and the compiler does not vectorise the compaction.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "env/core/geometry.h"

namespace imapsim::observation_kernels {

enum class Isa { kPortable, kAvx2, kAvx512 };

// Whether this CPU runs that version, and the one observations use by default: AVX2 when the CPU
// runs it (AVX-512 measured no faster), or the one the environment variable IMAPSIM_KERNELS names
// (portable, avx2 or avx512; an unknown name or one this CPU cannot run is an error), read once.
bool cpu_runs(Isa isa);
Isa default_isa();
const char* isa_name(Isa isa);

// One road point as the row writer reads it: position and unit direction contiguous (one 32-byte
// load), then the road type.
struct RoadPoint {
  Vec2 p;
  Vec2 dir;
  int type;
};

// Key of a point: its float squared distance's bits above its index. Non-negative floats order
// like their bits, so keys order by distance, ties by index.
inline std::uint64_t pack_key(float distance2, std::uint32_t index) {
  std::uint32_t bits;
  std::memcpy(&bits, &distance2, sizeof bits);
  return (static_cast<std::uint64_t>(bits) << 32) | index;
}

// Points begin..end-1 of the coordinate arrays.
struct IndexRange {
  int begin, end;
};

// For the points of ranges[0..count-1] in that order (coordinates xs, ys): writes the key of each
// point whose float squared distance to p, float((x - p.x)^2 + (y - p.y)^2) in double, is
// <= cutoff2, to keys[n], keys[n + 1], ...; returns the new n. The arrays must be readable
// kReadPast entries past every range's end, and up to kReadPast slots past the returned n may be
// written with garbage (the caller leaves that room).
inline constexpr int kReadPast = 8;
std::size_t append_keys_within(Isa isa, const double* xs, const double* ys, const IndexRange* ranges, int count,
                               Vec2 p, float cutoff2, std::uint64_t* keys, std::size_t n);

// Copies the keys of keys[0..n) that are >= limit (Keep::kAtLeast) or <= limit (Keep::kAtMost) to
// out[0], out[1], ..., in order; returns how many. out may be keys itself (an in-place
// compaction). Keys must be below 2^63 (a non-negative float's bits on top are), keys must be
// readable kReadPast entries past n, and up to kReadPast slots past the returned count may be
// written.
enum class Keep { kAtLeast, kAtMost };
std::size_t copy_keys_if(Isa isa, const std::uint64_t* keys, std::size_t n, Keep keep, std::uint64_t limit,
                         std::uint64_t* out);

// Rows of the observation's road section for the points keys[0..count-1] (their indices in the
// low 32 bits) in the frame at `origin` with heading (c, s): dx, dy, ux, uy clamped to
// [-radius, radius] and [-1, 1], then `tails[type]` (the type one-hot and the present flag).
// Each row is 4 + kTailFloats floats.
inline constexpr int kTailFloats = 8;
void write_road_rows(Isa isa, const RoadPoint* points, const std::uint64_t* keys, std::size_t count, Vec2 origin,
                     double c, double s, float radius, const float (*tails)[kTailFloats], float* out);

}  // namespace imapsim::observation_kernels
