#include "env/state_hash.h"

#include <cstdio>
#include <cstring>
#include <type_traits>

namespace imapsim {

namespace {

// FNV-1a, written here because it is a dozen lines and a fingerprint, not a cryptographic hash.
class Fnv1a {
 public:
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h_ = (h_ ^ p[i]) * 1099511628211ull;
  }
  template <typename T>
  void value(const T& v) {
    static_assert(std::is_arithmetic_v<T>);
    bytes(&v, sizeof v);
  }
  template <typename T>
  void values(const std::vector<T>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
  std::uint64_t get() const { return h_; }

 private:
  std::uint64_t h_ = 14695981039346656037ull;
};

}  // namespace

std::uint64_t state_hash(const EnvState& s) {
  Fnv1a h;
  h.value(s.step);
  h.value(static_cast<std::uint64_t>(s.agents.size()));
  for (const AgentState& a : s.agents) {
    h.value(a.x_m), h.value(a.y_m), h.value(a.cos_heading), h.value(a.sin_heading), h.value(a.speed_mps);
  }
  h.values(s.present);
  h.values(s.collided);
  h.values(s.offroad);
  h.value(static_cast<std::uint64_t>(s.collision_pairs.size()));
  for (const auto& [i, j] : s.collision_pairs) h.value(i), h.value(j);
  h.value(static_cast<std::uint64_t>(s.actions.size()));
  for (const Action& a : s.actions) h.value(a.accel_mps2), h.value(a.yaw_rate_radps);
  return h.get();
}

std::uint64_t observations_hash(const AgentMap<Observation>& observations) {
  Fnv1a h;
  for (const auto& [id, obs] : observations) h.value(id), h.values(obs);
  return h.get();
}

std::uint64_t step_result_hash(const StepResult& r) {
  Fnv1a h;
  for (const auto& [id, obs] : r.observations) h.value(id), h.values(obs);
  for (const auto& [id, v] : r.rewards) h.value(id), h.value(v);
  for (const auto& [id, v] : r.terminated) h.value(id), h.value(static_cast<std::uint8_t>(v));
  for (const auto& [id, v] : r.truncated) h.value(id), h.value(static_cast<std::uint8_t>(v));
  for (const auto& [id, info] : r.infos) {
    h.value(id), h.value(info.step), h.value(static_cast<std::uint8_t>(info.action_clipped));
    h.value(info.applied_action.accel_mps2), h.value(info.applied_action.yaw_rate_radps);
    h.value(static_cast<std::uint8_t>(info.collided)), h.value(static_cast<std::uint8_t>(info.offroad));
    h.values(info.collided_with);
    h.bytes(info.end_reason.data(), info.end_reason.size());
    h.value(static_cast<std::uint64_t>(info.end_reason.size()));
  }
  return h.get();
}

std::uint64_t bytes_hash(std::string_view bytes) {
  Fnv1a h;
  h.bytes(bytes.data(), bytes.size());
  return h.get();
}

std::string hash_hex(std::uint64_t hash) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

}  // namespace imapsim
