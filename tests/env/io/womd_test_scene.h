#pragma once
// Tiny WOMD JSON scenes built inline for the loader tests (nlohmann-json builds them; the
// loader under test does not use it), plus gzip compression for writing .json.gz inputs.
#include <zlib.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace imapsim::testing {

// `steps` steps (>= 11). Objects:
//   [0] vehicle id 101, 4.5 x 2.0 m, valid throughout, at (t, 0) m moving +x at 10 m/s
//   [1] vehicle id 102, 5.0 x 2.1 m, invalid at steps 0..4 (sentinel -10000), at (t + 15, 3.5)
//   [2] pedestrian id 103, invalid at step 20 when present (filler 0.0001), at (20, -5 + 0.1 t)
//   [3] vehicle id 104, parked at (60, 0), valid throughout
// Roads: lane (0,0)-(10,0)-(20,0), road_edge (0,-2)-(20,-2), stop_sign (20,1).
// tl_states: lane 7, stop/go/arrow_stop at steps 8/9/10, stop point (5,1).
// metadata: sdc_track_index 3, tracks_to_predict [1], objects_of_interest [102].
inline nlohmann::json small_womd_scene(int steps = 91) {
  using nlohmann::json;
  auto object = [&](const char* type, int id, double length, double width, auto valid_at, auto pos,
                    double vx, double heading, double sentinel) {
    json o;
    json position = json::array(), velocity = json::array(), head = json::array(), valid = json::array();
    for (int t = 0; t < steps; ++t) {
      const bool v = valid_at(t);
      const auto p = pos(t);
      position.push_back(v ? json{{"x", p.first}, {"y", p.second}} : json{{"x", sentinel}, {"y", sentinel}});
      velocity.push_back(v ? json{{"x", vx}, {"y", 0.0}} : json{{"x", sentinel}, {"y", sentinel}});
      head.push_back(v ? heading : sentinel);
      valid.push_back(v);
    }
    o["position"] = position;
    o["velocity"] = velocity;
    o["heading"] = head;
    o["valid"] = valid;
    o["length"] = length;
    o["width"] = width;
    o["type"] = type;
    o["id"] = id;
    o["goalPosition"] = {{"x", 90.0}, {"y", 0.0}};
    return o;
  };
  auto always = [](int) { return true; };
  json s;
  s["name"] = "small_scene.json";
  s["scenario_id"] = "abc123";
  s["objects"] = json::array({
      object("vehicle", 101, 4.5, 2.0, always, [](int t) { return std::pair{1.0 * t, 0.0}; }, 10.0, 0.0, -10000.0),
      object("vehicle", 102, 5.0, 2.1, [](int t) { return t >= 5; },
             [](int t) { return std::pair{1.0 * t + 15.0, 3.5}; }, 10.0, 0.1, -10000.0),
      object("pedestrian", 103, 0.8, 0.8, [](int t) { return t != 20; },
             [](int t) { return std::pair{20.0, -5.0 + 0.1 * t}; }, 0.0, 1.5707963267948966, 0.0001),
      object("vehicle", 104, 4.0, 1.9, always, [](int) { return std::pair{60.0, 0.0}; }, 0.0, 3.0, -10000.0),
  });
  s["roads"] = json::array({
      {{"type", "lane"}, {"geometry", json::array({{{"x", 0.0}, {"y", 0.0}}, {{"x", 10.0}, {"y", 0.0}}, {{"x", 20.0}, {"y", 0.0}}})}},
      {{"type", "road_edge"}, {"geometry", json::array({{{"x", 0.0}, {"y", -2.0}}, {{"x", 20.0}, {"y", -2.0}}})}},
      {{"type", "stop_sign"}, {"geometry", json::array({{{"x", 20.0}, {"y", 1.0}}})}},
  });
  s["tl_states"] = {{"7", {{"state", {"stop", "go", "arrow_stop"}},
                           {"x", {5.0, 5.0, 5.0}},
                           {"y", {1.0, 1.0, 1.0}},
                           {"z", {0.0, 0.0, 0.0}},
                           {"time_index", {8, 9, 10}}}}};
  s["metadata"] = {{"sdc_track_index", 3},
                   {"tracks_to_predict", json::array({{{"track_index", 1}, {"difficulty", 0}}})},
                   {"objects_of_interest", {102}}};
  return s;
}

// gzip (RFC 1952) of `data`, as `gzip` writes it.
inline std::string gzip_compress(const std::string& data) {
  z_stream zs{};
  if (deflateInit2(&zs, 6, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("deflateInit2 failed");
  std::string out(deflateBound(&zs, static_cast<uLong>(data.size())) + 64, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw std::runtime_error("deflate failed");
  return out;
}

}  // namespace imapsim::testing
