#pragma once
/// Deterministic seeding: every random draw comes from an RNG passed in, whose seed is derived
/// from the scenario seed and a stable key (sensor, frame, object), never from time or threads.

#include <cstdint>
#include <random>
#include <string_view>

namespace kinsim {

using Rng = std::mt19937_64;

/// SplitMix64 finaliser: a well-mixed 64-bit hash of x.
inline uint64_t Mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// FNV-1a of a string, for keys such as sensor names.
inline uint64_t HashKey(std::string_view key) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : key) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

/// A sub-seed of `seed` for the stable key (name, index).
inline uint64_t SubSeed(uint64_t seed, std::string_view name, uint64_t index = 0) {
  return Mix64(Mix64(seed ^ HashKey(name)) + index);
}

}  // namespace kinsim
