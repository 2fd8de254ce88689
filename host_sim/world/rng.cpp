// Deterministic random numbers (see rng.hpp).
#include "hm/sim/rng.hpp"

#include <cmath>

namespace hm {
namespace sim {
namespace {

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace

Rng::Rng(uint64_t seed) : seed_(seed), engine_(seed) {}

Rng Rng::stream(uint64_t stream_id) const {
  return Rng(splitmix64(seed_ ^ splitmix64(stream_id)));
}

uint64_t Rng::next_u64() {
  return engine_();
}

double Rng::uniform01() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double Rng::uniform(double lo, double hi) {
  return lo + (hi - lo) * uniform01();
}

double Rng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, s;
  do {
    u = 2.0 * uniform01() - 1.0;
    v = 2.0 * uniform01() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

double Rng::normal(double mean, double sigma) {
  if (sigma == 0.0) return mean;
  return mean + sigma * normal();
}

bool Rng::bernoulli(double p) {
  if (p <= 0.0) return false;
  if (p >= 1.0) return true;
  return uniform01() < p;
}

}  // namespace sim
}  // namespace hm

// Notes
// - Only +, *, sqrt (correctly rounded by IEEE 754) and log are used on the random bits; glibc's
//   log is deterministic for a given build, so a seed reproduces byte for byte on a platform.
// - stream(): splitmix64 decorrelates nearby seeds and stream ids before seeding mt19937_64.
