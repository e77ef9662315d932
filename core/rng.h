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

/// The C library's rand() as glibc computes it (random(3)'s additive feedback generator,
/// TYPE_3: x[i] = x[i-31] + x[i-3] over 31 words, seeded by srand's Park-Miller sequence and
/// 310 discarded draws), with its state in the object instead of one process-wide global.
/// PCL's SAC-IA and prerejective RANSAC draw from rand(): with one of these per registration,
/// a registration draws what srand(seed) then rand() gave it alone, while others run beside it.
class CRand {
 public:
  static constexpr int kMax = 2147483647;  // glibc's RAND_MAX

  explicit CRand(unsigned seed) {
    int32_t word = static_cast<int32_t>(seed == 0 ? 1 : seed);
    state_[0] = word;
    for (int i = 1; i < 31; ++i) {  // state[i] = 16807 * state[i - 1] % (2^31 - 1), without overflow
      const long hi = word / 127773, lo = word % 127773;
      long next = 16807 * lo - 2836 * hi;
      if (next < 0) next += 2147483647;
      state_[i] = word = static_cast<int32_t>(next);
    }
    for (int i = 0; i < 310; ++i) (*this)();
  }

  /// The next draw, in [0, kMax].
  int operator()() {
    const uint32_t value = static_cast<uint32_t>(state_[front_]) + static_cast<uint32_t>(state_[rear_]);
    state_[front_] = static_cast<int32_t>(value);
    front_ = front_ == 30 ? 0 : front_ + 1;
    rear_ = rear_ == 30 ? 0 : rear_ + 1;
    return static_cast<int>(value >> 1);
  }

  /// PCL's getRandomIndex(n): an index in [0, n).
  int Index(int n) { return static_cast<int>(n * ((*this)() / (kMax + 1.0))); }

 private:
  int32_t state_[31];
  int front_ = 3, rear_ = 0;
};

}  // namespace kinsim
