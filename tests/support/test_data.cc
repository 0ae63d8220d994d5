#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#ifndef IMAPSIM_SOURCE_DIR_DEFAULT
#error "IMAPSIM_SOURCE_DIR_DEFAULT must be defined by the build"
#endif

namespace imapsim::testing {

namespace fs = std::filesystem;

fs::path source_dir() {
  if (const char* env = std::getenv("IMAPSIM_SOURCE_DIR"); env && *env) return env;
  return IMAPSIM_SOURCE_DIR_DEFAULT;
}

fs::path shared_data_dir() {
  fs::path dir;
  if (const char* env = std::getenv("IMAPSIM_DATA"); env && *env)
    dir = env;
  else
    dir = source_dir() / ".." / "shared" / "data";
  if (!fs::is_directory(dir))
    throw std::runtime_error("test data directory " + dir.string() +
                             " does not exist: set IMAPSIM_DATA to the shared data folder");
  return fs::canonical(dir);
}

namespace {
struct TempRoot {
  fs::path path;
  TempRoot() {
    path = fs::temp_directory_path() / ("imapsim-test-" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~TempRoot() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
}  // namespace

fs::path temp_dir() {
  static TempRoot root;
  static std::atomic<int> counter{0};
  std::string name = "t";
  if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info())
    name = std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : name)
    if (c == '/') c = '_';
  fs::path dir = root.path / (name + "-" + std::to_string(counter++));
  fs::create_directories(dir);
  return dir;
}

fs::path write_file(const fs::path& path, const std::string& content) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << content;
  if (!out) throw std::runtime_error("cannot write " + path.string());
  return path;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace imapsim::testing
