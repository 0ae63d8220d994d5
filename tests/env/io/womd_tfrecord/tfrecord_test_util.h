#pragma once
// Small helpers shared by the TFRecord tests: hand-built Scenario protos and file surgery.
#include <cstdint>
#include <filesystem>
#include <string>

#include "womd_scenario.pb.h"

namespace imapsim::testing {

// A two-vehicle, 11-step scenario with one lane, one stop sign and a traffic light: small
// enough to fuzz from, complete enough to exercise every conversion path.
inline womd_proto::Scenario tiny_scenario_proto() {
  womd_proto::Scenario s;
  s.set_scenario_id("tiny01");
  for (int t = 0; t < 11; ++t) s.add_timestamps_seconds(0.1 * t);
  s.set_current_time_index(10);
  for (int i = 0; i < 2; ++i) {
    auto* tr = s.add_tracks();
    tr->set_id(100 + i);
    tr->set_object_type(1);
    for (int t = 0; t < 11; ++t) {
      auto* st = tr->add_states();
      st->set_center_x(10.0 * i + 1.0 * t);
      st->set_center_y(2.0 * i);
      st->set_length(4.5f);
      st->set_width(2.0f);
      st->set_height(1.5f);
      st->set_heading(0.25f);
      st->set_velocity_x(10.0f);
      st->set_velocity_y(0.0f);
      st->set_valid(!(i == 1 && t == 0));
    }
  }
  auto* lane = s.add_map_features();
  lane->set_id(7);
  for (int k = 0; k < 3; ++k) {
    auto* p = lane->mutable_lane()->add_polyline();
    p->set_x(k * 5.0);
    p->set_y(0.0);
  }
  auto* stop = s.add_map_features();
  stop->set_id(8);
  stop->mutable_stop_sign()->mutable_position()->set_x(15.0);
  stop->mutable_stop_sign()->mutable_position()->set_y(1.0);
  for (int t = 0; t < 11; ++t) {
    auto* ls = s.add_dynamic_map_states()->add_lane_states();
    ls->set_lane(7);
    ls->set_state(t < 5 ? 6 : 4);  // go, then stop
    ls->mutable_stop_point()->set_x(14.0);
  }
  return s;
}

inline std::string serialize(const womd_proto::Scenario& s) {
  std::string out;
  s.SerializeToString(&out);
  return out;
}

}  // namespace imapsim::testing
