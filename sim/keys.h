#pragma once
/// Finding the keys around a time, shared by keyframed motion, joint tracks and keyed poses.

#include <cstddef>

namespace kinsim::sim {

/// For n >= 1 keys at non-decreasing times time_at(0..n-1): the last key i at or before t and
/// the fraction s in [0, 1) of the way to key i + 1, clamped at the ends (s = 0 there).
template <class TimeAt>
void KeySegment(size_t n, double t, const TimeAt& time_at, size_t* i, double* s) {
  *i = 0;
  *s = 0;
  if (n == 1 || t <= time_at(0)) return;
  if (t >= time_at(n - 1)) {
    *i = n - 1;
    return;
  }
  size_t lo = 0, hi = n - 1;  // time_at(lo) < t < time_at(hi)
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    (time_at(mid) <= t ? lo : hi) = mid;
  }
  *i = lo;
  *s = (t - time_at(lo)) / (time_at(hi) - time_at(lo));
}

}  // namespace kinsim::sim
