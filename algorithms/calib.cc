#include "algorithms/calib.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "core/check.h"

namespace kinsim::algorithms {

DepthCalibration::DepthCalibration(int width, int height, int blocks_x, int blocks_y)
    : width_(width), height_(height), blocks_x_(blocks_x), blocks_y_(blocks_y),
      sums_(static_cast<size_t>(blocks_x) * blocks_y) {
  KINSIM_THROW_UNLESS(width > 0 && height > 0 && blocks_x >= 1 && blocks_y >= 1 && blocks_x <= width && blocks_y <= height,
                      "depth calibration: ", blocks_x, " x ", blocks_y, " blocks on a ", width, " x ", height, " image");
}

void DepthCalibration::Add(const Image<float>& measured, const Image<float>& truth) {
  KINSIM_THROW_UNLESS(measured.width() == width_ && measured.height() == height_ && truth.width() == width_ &&
                          truth.height() == height_,
                      "depth calibration: a ", measured.width(), " x ", measured.height(), " capture for a ", width_, " x ",
                      height_, " sensor");
  for (int v = 0; v < height_; ++v) {
    const int by = v * blocks_y_ / height_;
    for (int u = 0; u < width_; ++u) {
      const double z = measured(u, v), t = truth(u, v);
      if (z <= 0 || t <= 0) continue;
      Sums& s = sums_[static_cast<size_t>(by) * blocks_x_ + u * blocks_x_ / width_];
      const double z2 = z * z, e = z - t;
      s.ata[0] += z2 * z2, s.ata[1] += z2 * z, s.ata[2] += z2, s.ata[3] += z2, s.ata[4] += z, s.ata[5] += 1;
      s.atb[0] += z2 * e, s.atb[1] += z * e, s.atb[2] += e;
      s.z_min = std::min(s.z_min, z), s.z_max = std::max(s.z_max, z);
      ++s.n, ++samples_;
    }
  }
}

void DepthCalibration::Fit() {
  // Each block's coefficients, then per pixel by bilinear interpolation between block centres.
  std::vector<Eigen::Vector3d> coef(sums_.size(), Eigen::Vector3d::Zero());
  for (size_t k = 0; k < sums_.size(); ++k) {
    const Sums& s = sums_[k];
    if (s.n < 10) continue;
    Eigen::Matrix3d m;
    m << s.ata[0], s.ata[1], s.ata[2], s.ata[1], s.ata[3], s.ata[4], s.ata[2], s.ata[4], s.ata[5];
    const Eigen::Vector3d rhs(s.atb[0], s.atb[1], s.atb[2]);
    if (s.z_max - s.z_min > 0.5) {  // depths spread enough for a quadratic
      coef[k] = m.ldlt().solve(rhs);
    } else if (s.z_max - s.z_min > 0.1) {  // a line
      coef[k].tail<2>() = m.bottomRightCorner<2, 2>().ldlt().solve(rhs.tail<2>());
    } else {
      coef[k][2] = rhs[2] / s.ata[5];
    }
    if (!coef[k].allFinite()) coef[k].setZero();
  }
  a_ = Image<float>(width_, height_), b_ = Image<float>(width_, height_), c_ = Image<float>(width_, height_);
  const double bw = static_cast<double>(width_) / blocks_x_, bh = static_cast<double>(height_) / blocks_y_;
  for (int v = 0; v < height_; ++v) {
    const double gy = std::clamp((v + 0.5) / bh - 0.5, 0.0, blocks_y_ - 1.0);
    const int y0 = std::min(static_cast<int>(gy), blocks_y_ - 1), y1 = std::min(y0 + 1, blocks_y_ - 1);
    const double fy = gy - y0;
    for (int u = 0; u < width_; ++u) {
      const double gx = std::clamp((u + 0.5) / bw - 0.5, 0.0, blocks_x_ - 1.0);
      const int x0 = std::min(static_cast<int>(gx), blocks_x_ - 1), x1 = std::min(x0 + 1, blocks_x_ - 1);
      const double fx = gx - x0;
      const auto at = [&](int x, int y) -> const Eigen::Vector3d& { return coef[static_cast<size_t>(y) * blocks_x_ + x]; };
      const Eigen::Vector3d k = (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) + fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
      a_(u, v) = static_cast<float>(k[0]), b_(u, v) = static_cast<float>(k[1]), c_(u, v) = static_cast<float>(k[2]);
    }
  }
}

void DepthCalibration::Apply(Image<float>* depth) const {
  if (!fitted()) return;
  KINSIM_THROW_UNLESS(depth->width() == width_ && depth->height() == height_, "depth calibration: a ", depth->width(), " x ",
                      depth->height(), " frame for a ", width_, " x ", height_, " sensor");
  float* __restrict z = depth->data();
  const float* __restrict a = a_.data();
  const float* __restrict b = b_.data();
  const float* __restrict c = c_.data();
  const size_t n = depth->size();
  for (size_t i = 0; i < n; ++i) {
    const float e = (a[i] * z[i] + b[i]) * z[i] + c[i];
    z[i] = z[i] > 0.f ? z[i] - e : 0.f;
  }
}

}  // namespace kinsim::algorithms
