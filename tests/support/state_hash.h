#pragma once
// Bitwise hashes of episode data for determinism tests (FNV-1a over the raw bytes, so that any
// difference in any bit shows).
#include <cstdint>
#include <cstring>

#include "env/env.h"

namespace imapsim::testing {

class Fnv1a {
 public:
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h_ = (h_ ^ p[i]) * 1099511628211ull;
  }
  template <typename T>
  void value(const T& v) {
    bytes(&v, sizeof(T));
  }
  std::uint64_t digest() const { return h_; }

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

inline std::uint64_t hash_observations(const AgentMap<Observation>& obs) {
  Fnv1a h;
  for (const auto& [id, o] : obs) {
    h.value(id);
    h.bytes(o.data(), o.size() * sizeof(float));
  }
  return h.digest();
}

inline std::uint64_t hash_state(const EnvState& s) {
  Fnv1a h;
  h.value(s.step);
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    h.value(s.present[i]);
    if (!s.present[i]) continue;
    const AgentState& a = s.agents[i];
    h.value(a.x_m), h.value(a.y_m), h.value(a.cos_heading), h.value(a.sin_heading), h.value(a.speed_mps);
    h.value(s.collided[i]), h.value(s.offroad[i]);
  }
  return h.digest();
}

inline std::uint64_t hash_step(const StepResult& r) {
  Fnv1a h;
  h.value(hash_observations(r.observations));
  for (const auto& [id, v] : r.rewards) h.value(id), h.value(v);
  for (const auto& [id, v] : r.terminated) h.value(v);
  for (const auto& [id, v] : r.truncated) h.value(v);
  return h.digest();
}

}  // namespace imapsim::testing
