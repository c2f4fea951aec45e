// Counter-based random numbers: a sample's numbers are a hash of its indices, so results
// do not depend on the order (or the thread) in which samples are drawn.
#pragma once

#include <cstdint>

namespace aplod {

// SplitMix64's finalizer (Steele, Lea, Flood 2014): a bijective 64-bit mix.
inline uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// The top 53 bits of h as a double in [0, 1).
inline double unitInterval(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

}  // namespace aplod
