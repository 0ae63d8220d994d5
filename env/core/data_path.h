#pragma once
// Where data files are: the data root and the one rule for paths written in scenario files.
// In env/core so that every library (controllers resolving their model files included) uses it.
#include <filesystem>
#include <string>

namespace imapsim {

// The scene data folder: $IMAPSIM_DATA, else <cwd>/../shared/data.
std::filesystem::path data_root();

// The one rule for file paths written in a scenario (scene, model files): "$IMAPSIM_DATA/..."
// against data_root(); absolute paths as they are; anything else relative to `base_dir` (the
// YAML's folder; an empty base_dir means the working directory).
std::filesystem::path resolve_data_path(const std::string& spec, const std::filesystem::path& base_dir);

}  // namespace imapsim
