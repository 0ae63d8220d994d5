#pragma once
// 64-bit fingerprints of episode states and step results, for determinism checks: two runs are
// bit-identical step by step when their fingerprints agree (FNV-1a over the exact bytes of
// every double, flag and id, in a fixed order; no floating-point formatting involved).
#include <cstdint>
#include <string>
#include <string_view>

#include "env/env.h"
#include "env/env_state.h"

namespace imapsim {

// The simulated world: step, every agent's pose and speed, presence, collision and offroad flags,
// collision pairs and applied actions. The episode bookkeeping (live flags, path progress) shows
// in the step results' rewards and end flags.
std::uint64_t state_hash(const EnvState& state);
// Every observation's floats, by agent id.
std::uint64_t observations_hash(const AgentMap<Observation>& observations);
// Observations, rewards, terminated/truncated flags and the infos' engine fields (not `extra`,
// which carries wall-clock timings).
std::uint64_t step_result_hash(const StepResult& result);
// FNV-1a of raw bytes (e.g. a file's content, to tell whether it changed).
std::uint64_t bytes_hash(std::string_view bytes);
// 16 lower-case hex digits.
std::string hash_hex(std::uint64_t hash);

}  // namespace imapsim
