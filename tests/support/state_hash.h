#pragma once
// The tests' names for the engine's fingerprints (env/state_hash.h): FNV-1a over the raw bytes, so
// that any difference in any bit shows.
#include "env/state_hash.h"

namespace imapsim::testing {

inline std::uint64_t hash_observations(const AgentMap<Observation>& obs) { return observations_hash(obs); }
inline std::uint64_t hash_state(const EnvState& s) { return state_hash(s); }
inline std::uint64_t hash_step(const StepResult& r) { return step_result_hash(r); }

}  // namespace imapsim::testing
