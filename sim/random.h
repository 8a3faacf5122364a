// Deterministic randomness for the simulator.
//
// Every random draw in V2V-Sim derives from the scene seed through SplitMix64, a small
// counter-based generator whose output is fixed by its spec, so the same seed gives the
// same bytes on every platform, compiler and thread count (std:: distributions are not
// portable across standard libraries, which is why they are not used). HashSeed() makes
// independent streams from (seed, key...) so parallel work never shares a stream.
#pragma once

#include <cmath>
#include <cstdint>
#include <initializer_list>

namespace v2v::sim {

inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A stream id from a seed and any number of keys (actor id, frame, column, ...).
inline uint64_t HashSeed(uint64_t seed, std::initializer_list<uint64_t> keys) {
  uint64_t h = SplitMix64(seed);
  for (uint64_t k : keys) h = SplitMix64(h ^ SplitMix64(k + 0x632BE59BD9B4E019ull));
  return h;
}

// Uniform double in [0, 1) from 64 random bits (53-bit mantissa).
inline double ToUnit(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}

  uint64_t NextU64() { return SplitMix64(state_++); }
  double Uniform() { return ToUnit(NextU64()); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Integer in [lo, hi] inclusive.
  int UniformInt(int lo, int hi) {
    return lo + static_cast<int>(NextU64() % static_cast<uint64_t>(hi - lo + 1));
  }
  bool Bernoulli(double p) { return Uniform() < p; }
  // Standard normal (Box–Muller; one value per call, deterministic).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

 private:
  uint64_t state_;
};

}  // namespace v2v::sim
