// Seeded, platform-independent random numbers. std:: distributions do not promise the same
// values on every platform (their algorithms are the library's choice); these do.
//
// Counter-based use: a sample's numbers are a hash of its indices (splitmix of a key), so
// results do not depend on the order (or the thread) in which samples are drawn. Sequential
// use: SplitMix64, a generator whose k-th value is splitmix(seed + k gamma).
//
// Based on: Steele, Lea, Flood. Fast splittable pseudorandom number generators. 2014.
#pragma once

#include <cstdint>

namespace aplod {

inline constexpr uint64_t kSplitMixGamma = 0x9e3779b97f4a7c15ull;

// SplitMix64's step and finalizer: a bijective 64-bit mix of x + gamma.
inline uint64_t splitmix(uint64_t x) {
  x += kSplitMixGamma;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// The top 53 bits of h as a double in [0, 1).
inline double unitInterval(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// The SplitMix64 generator from a seed.
struct SplitMix64 {
  uint64_t state = 0;

  uint64_t next() {
    const uint64_t value = splitmix(state);
    state += kSplitMixGamma;
    return value;
  }
  double uniform() { return unitInterval(next()); }     // [0, 1)
  double symmetric() { return 2.0 * uniform() - 1.0; }  // [-1, 1)
};

}  // namespace aplod
