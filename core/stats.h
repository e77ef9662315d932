#pragma once
/// Order statistics by partial sort, the one helper every median and percentile in kinsim uses.

#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/check.h"

namespace kinsim {

/// The element at quantile q in [0, 1] of `v`: the one at index min(n - 1, floor(q n)) of the
/// sorted order. Partially sorts `v` in place (no allocation, for loops that keep a buffer);
/// `v` must not be empty.
template <class T>
T QuantileInPlace(std::vector<T>& v, double q) {
  KINSIM_DEMAND(!v.empty() && q >= 0 && q <= 1);
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

/// The median (the upper one of an even count), as QuantileInPlace(v, 0.5).
template <class T>
T MedianInPlace(std::vector<T>& v) {
  return QuantileInPlace(v, 0.5);
}

}  // namespace kinsim
