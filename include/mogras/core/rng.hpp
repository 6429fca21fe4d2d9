#pragma once
// Deterministic random streams. A stream is keyed by (run seed, ids...) - scene index, clip
// id, candidate index - never by rank or thread, so results do not depend on how work is
// distributed. Distributions are implemented here (not <random>'s), so numbers are identical
// across standard libraries.
// See docs/architecture.md, "Determinism".
#include <cstdint>
#include <initializer_list>
#include <string_view>

namespace mogras {

/// 64-bit hash of a string (FNV-1a), for keying streams by names such as scene ids.
std::uint64_t hash_string(std::string_view s);

/// One step of splitmix64: advances `state` and returns the next mixed 64-bit value.
std::uint64_t splitmix64(std::uint64_t& state);

/// xoshiro256** generator seeded through splitmix64 from a list of keys.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : Rng({seed}) {}
  Rng(std::initializer_list<std::uint64_t> keys);

  std::uint64_t next_u64();
  /// Uniform in [0, 1).
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [lo, hi] (inclusive), unbiased.
  std::int64_t uniform_int(std::int64_t lo, std::int64_t hi);
  /// Standard normal (Box-Muller, both values used).
  double normal();
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  bool bernoulli(double p) { return uniform() < p; }

 private:
  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace mogras
