#pragma once
/// Depth-bias calibration after seed 001 (Dou & Fuchs): the image is split into blocks (20 x 15
/// by default) and in each a quadratic of the measured depth, e(z) = a z^2 + b z + c, is fitted
/// by least squares to the error against planes of known depth, from captures at several
/// distances. The correction interpolates the blocks' coefficients bilinearly between block
/// centres and subtracts e(z) from each measured depth. Seed 001's Fig. 7 finds this
/// regional quadratic better than a global linear or quadratic fit.

#include <array>
#include <vector>

#include "core/image.h"

namespace kinsim::algorithms {

class DepthCalibration {
 public:
  DepthCalibration() = default;
  DepthCalibration(int width, int height, int blocks_x = 20, int blocks_y = 15);

  /// Adds one capture: each pixel measured (> 0) where the truth (> 0) is known.
  void Add(const Image<float>& measured, const Image<float>& truth);
  /// Solves each block's quadratic; a block with too few samples, or samples at too few
  /// distances, gets the linear or constant fit its data allow (0 without data).
  void Fit();
  /// Corrects measured depths in place (0 stays 0). Identity before Fit.
  void Apply(Image<float>* depth) const;
  bool fitted() const { return !a_.empty(); }
  /// Samples added so far.
  size_t samples() const { return samples_; }

 private:
  int width_ = 0, height_ = 0, blocks_x_ = 0, blocks_y_ = 0;
  // Per block: the normal equations of (z^2, z, 1) against the error, upper triangle + rhs.
  struct Sums {
    std::array<double, 6> ata{};  // phi phi^T for phi = (z^2, z, 1): entries 00 01 02 11 12 22
    std::array<double, 3> atb{};
    double z_min = 1e30, z_max = 0;
    size_t n = 0;
  };
  std::vector<Sums> sums_;
  Image<float> a_, b_, c_;  // per pixel, interpolated
  size_t samples_ = 0;
};

}  // namespace kinsim::algorithms
