#pragma once
// Where the benchmarks find real data: $IMAPSIM_DATA, else <source>/../shared/data (the same
// rule as the tests, tests/support/test_data.h). bench/CMakeLists.txt defines the source path.
#include <cstdlib>
#include <filesystem>

#ifndef IMAPSIM_SOURCE_DIR_DEFAULT
#error "IMAPSIM_SOURCE_DIR_DEFAULT must be defined by bench/CMakeLists.txt"
#endif

namespace imapsim::bench {

inline std::filesystem::path source_dir() {
  if (const char* env = std::getenv("IMAPSIM_SOURCE_DIR"); env && *env) return env;
  return IMAPSIM_SOURCE_DIR_DEFAULT;
}

inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("IMAPSIM_DATA"); env && *env) return env;
  return source_dir() / ".." / "shared" / "data";
}

}  // namespace imapsim::bench
