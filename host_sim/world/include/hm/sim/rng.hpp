// The simulator's only source of randomness: byte-identical sequences for a seed on any platform.
#pragma once

#include <cstdint>
#include <random>

namespace hm {
namespace sim {

/// Deterministic random numbers. The engine is std::mt19937_64, whose output sequence the C++
/// standard fixes; every distribution is implemented here because libstdc++'s are
/// implementation-defined. Each model owns its own Rng made with stream(), so adding a sensor does
/// not change the numbers another sensor sees.
class Rng {
 public:
  /// seed: any 64-bit value.
  explicit Rng(uint64_t seed);
  /// An independent generator for sub-model `stream_id`, derived from this one's seed (does not
  /// advance this generator).
  Rng stream(uint64_t stream_id) const;
  /// The seed this generator was made with.
  uint64_t seed() const { return seed_; }
  /// Next raw 64-bit output of the engine.
  uint64_t next_u64();
  /// Uniform double in [0, 1) with 53 random bits.
  double uniform01();
  /// Uniform double in [lo, hi).
  double uniform(double lo, double hi);
  /// Standard normal N(0, 1) by the Marsaglia polar method (pairs; the second value is cached).
  double normal();
  /// Normal with mean and standard deviation sigma (sigma >= 0; 0 gives mean exactly).
  double normal(double mean, double sigma);
  /// True with probability p (p clamped to [0, 1]).
  bool bernoulli(double p);

 private:
  uint64_t seed_;
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace sim
}  // namespace hm
