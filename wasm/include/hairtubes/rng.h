// A seeded, portable RNG and float mapping (splitmix64), so native and wasm draw bit-identical numbers.
// std:: distributions differ between libstdc++ and libc++; we never use them.
#pragma once
#include <cstdint>

namespace hairtubes {

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  uint64_t state_;
};

// A stream derived from a seed and a stream id (tube id, purpose), independent of draw order elsewhere.
inline uint64_t mixSeed(uint64_t seed, uint64_t stream) {
  Rng r(seed ^ (stream * 0xD1B54A32D192ED03ull));
  return r.next();
}

}  // namespace hairtubes
