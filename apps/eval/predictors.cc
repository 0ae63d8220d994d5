#include "apps/eval/predictors.h"

#include "agents/sampp/sampp_predictor.h"

namespace imapsim::eval {

const std::vector<RowSpec>& table_rows() {
  static const std::vector<RowSpec> rows = {
      {"cv", "Const. velocity", "", "constant_velocity"},
      {"sampp", "SAMPP*", "sampp.pt", "sampp"},
      {"sampp_plan", "SAMPP*(plan)", "sampp_plan.pt", "sampp_plan", true},
      {"no_interact", "No Interact.", "imap_no_interact.pt", "imap"},
      {"interact", "+Interact.", "imap_interact.pt", "imap"},
      {"map", "+Map", "imap_map.pt", "imap"},
      {"map_nlls", "+NLLS", "imap_map_nlls.pt", "imap"},
  };
  return rows;
}

std::shared_ptr<learning::Predictor> make_row_predictor(const RowSpec& row, const std::filesystem::path& model_file) {
  sampp::register_learned_predictors();
  learning::PredictorOptions o;
  o.model_file = model_file;
  return learning::make_predictor(row.predictor, o);
}

}  // namespace imapsim::eval
