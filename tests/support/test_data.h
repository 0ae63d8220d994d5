#pragma once
// Locates test inputs. Real WOMD data lives outside the repository, under $IMAPSIM_DATA
// (default: <source>/../shared/data). A test that needs it fails loudly when it is missing,
// never skips: CI always has it.
#include <filesystem>
#include <string>

namespace imapsim::testing {

// The repository root (set by CTest through IMAPSIM_SOURCE_DIR, else the compile-time path).
std::filesystem::path source_dir();
// $IMAPSIM_DATA or <source>/../shared/data; throws (failing the test) when it does not exist.
std::filesystem::path shared_data_dir();
// A fresh empty temporary directory unique to the calling test; removed at exit of the process.
std::filesystem::path temp_dir();
// Writes `content` to `path` (binary) and returns path.
std::filesystem::path write_file(const std::filesystem::path& path, const std::string& content);
// Reads a whole file.
std::string read_file(const std::filesystem::path& path);

}  // namespace imapsim::testing
