#pragma once
// Guards for files the CLI writes: never overwrite without --force, create missing folders.
#include <filesystem>

namespace imapsim {

// Prepares `path` for writing a new file: throws Error naming it when it already exists and
// `force` is false (or when it is a folder), creates its missing parent folders.
void prepare_output_file(const std::filesystem::path& path, bool force);

// Prepares a folder for per-step frames: creates it (and parents) when missing; throws Error
// when it is a file, or when it holds anything and `force` is false. With force, existing
// files are kept and the frames written over them.
void prepare_output_dir(const std::filesystem::path& dir, bool force);

// dir / "frame_000042.png" for index 42: zero-padded so names sort in step order.
std::filesystem::path frame_file(const std::filesystem::path& dir, int index);

}  // namespace imapsim
