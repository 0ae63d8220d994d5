#pragma once
// Plausibility bounds the scene readers apply to recorded numbers at valid steps. Real data
// stays far inside them (WOMD's global coordinates within about 4e4 m, its fastest agent under
// 100 m/s; NGSIM's local frames within a few km): they catch garbage (sentinels, unit mix-ups,
// overflowed literals), not unusual driving. Internal to the readers under env/io.
namespace imapsim::io {

inline constexpr double kMaxAbsCoordinateM = 1e6;
inline constexpr double kMaxAbsVelocityMps = 1e3;
inline constexpr double kMaxAbsHeadingRad = 1e4;
inline constexpr double kMaxSizeM = 100.0;

}  // namespace imapsim::io
