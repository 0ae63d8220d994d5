#include "render/output_path.h"

#include <cstdio>
#include <system_error>

#include "env/core/error.h"

namespace imapsim {

namespace fs = std::filesystem;

namespace {
void create_folders(const fs::path& dir, const fs::path& for_path) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) IMAPSIM_FAIL(for_path.string(), ": cannot create folder ", dir.string(), ": ", ec.message());
}
}  // namespace

void prepare_output_file(const fs::path& path, bool force) {
  if (path.empty()) IMAPSIM_FAIL("output path is empty");
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (fs::exists(st)) {
    if (fs::is_directory(st)) IMAPSIM_FAIL(path.string(), ": is a folder, expected a file path");
    if (!force) IMAPSIM_FAIL(path.string(), ": already exists (pass --force to overwrite)");
  }
  create_folders(path.parent_path(), path);
}

void prepare_output_dir(const fs::path& dir, bool force) {
  if (dir.empty()) IMAPSIM_FAIL("output folder path is empty");
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) IMAPSIM_FAIL(dir.string(), ": exists and is not a folder");
    if (!force && !fs::is_empty(dir, ec))
      IMAPSIM_FAIL(dir.string(), ": folder is not empty (pass --force to write into it)");
    return;
  }
  create_folders(dir, dir);
}

fs::path frame_file(const fs::path& dir, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", index);
  return dir / name;
}

}  // namespace imapsim
