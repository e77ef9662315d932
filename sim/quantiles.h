#pragma once
/// Draws by table lookup for the per-pixel noise loops.

#include <algorithm>
#include <cmath>
#include <vector>

namespace kinsim::sim::internal {

/// The inverse CDF of a distribution on a table of quantiles, so that a draw is one
/// counter-based uniform and a lookup: no rejection loop or logarithm per native pixel.
class Quantiles {
 public:
  /// From the (unnormalized) density `pdf` over [lo, hi], integrated on a fine grid.
  template <typename Pdf>
  Quantiles(double lo, double hi, Pdf pdf) {
    constexpr int kGrid = 60000;
    const double step = (hi - lo) / kGrid;
    std::vector<double> cdf(kGrid + 1, 0.0);
    for (int i = 1; i <= kGrid; ++i) cdf[i] = cdf[i - 1] + 0.5 * step * (pdf(lo + (i - 1) * step) + pdf(lo + i * step));
    int j = 0;
    for (int q = 0; q <= kSize; ++q) {
      const double target = (q + 0.5) / (kSize + 1) * cdf[kGrid];
      while (j < kGrid - 1 && cdf[j + 1] < target) ++j;
      const double t = (target - cdf[j]) / std::max(cdf[j + 1] - cdf[j], 1e-300);
      table_[q] = static_cast<float>(lo + (j + t) * step);
    }
  }
  /// The quantile at u in (0, 1), linearly interpolated.
  float operator()(float u) const {
    const float x = u * kSize;
    const int i = std::min(static_cast<int>(x), kSize - 1);
    return table_[i] + (x - i) * (table_[i + 1] - table_[i]);
  }

 private:
  static constexpr int kSize = 4096;
  float table_[kSize + 1];
};

/// Gamma(shape, 1).
inline Quantiles GammaQuantiles(double shape) {
  return Quantiles(0.0, 60.0, [shape](double x) { return x <= 0 ? 0.0 : std::exp((shape - 1) * std::log(x) - x); });
}
/// The standard normal.
inline Quantiles NormalQuantiles() {
  return Quantiles(-8.0, 8.0, [](double x) { return std::exp(-0.5 * x * x); });
}

}  // namespace kinsim::sim::internal
