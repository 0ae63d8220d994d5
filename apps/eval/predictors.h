#pragma once
// The rows of the ablation table: which registered predictor (learning/predictor.h) and which
// model file each row evaluates.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "learning/predictor.h"

namespace imapsim::eval {

// A row of the table: display name, JSON name, default model file name (empty for CV).
struct RowSpec {
  std::string key;      // "cv", "sampp", "sampp_plan", "no_interact", "interact", "map", "map_nlls"
  std::string label;    // "SAMPP*", "+Map", ...
  std::string default_file;  // inside the models directory
  std::string predictor;     // its name in the predictor registry
  bool ego_future_is_input = false;  // SAMPP*(plan): the ego's logged future is given, not predicted
};
const std::vector<RowSpec>& table_rows();

// The row's predictor on `model_file` (ignored by constant velocity). Throws Error naming the
// file when it is not a model of the row's family.
std::shared_ptr<learning::Predictor> make_row_predictor(const RowSpec& row, const std::filesystem::path& model_file = {});

}  // namespace imapsim::eval
