#include "algorithms/calib/calib.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "core/check.h"

namespace kinsim::algorithms {

std::vector<ParamField> CalibOptions::Fields() {
  return {{"blocks_x", &blocks_x, "blocks across the image, at most its width (1 with blocks_y 1: a global fit)", AtLeast(1)},
          {"blocks_y", &blocks_y, "blocks down the image, at most its height", AtLeast(1)},
          {"degree", EnumRef{&degree, {{"linear", 1}, {"quadratic", 2}}}, "the bias polynomial in the measured depth"},
          {"overlap_px", &overlap_px, "a block's fit also takes the samples this far outside it (px)", AtLeast(0)},
          {"min_samples", &min_samples, "a block with fewer samples gets no correction", AtLeast(3)}};
}

void CalibOptions::Check() const {}

namespace {

/// For each pixel coordinate 0..size-1, the first and last of `blocks` equal blocks whose range,
/// widened by `overlap` on both sides, holds it (block k holds x with floor(x * blocks / size) = k).
std::vector<std::array<int, 2>> BlocksOf(int size, int blocks, int overlap) {
  std::vector<std::array<int, 2>> out(size, {blocks, -1});
  for (int k = 0; k < blocks; ++k) {
    // The first x with floor(x * blocks / size) >= k is ceil(k * size / blocks).
    const int begin = static_cast<int>((static_cast<long>(k) * size + blocks - 1) / blocks);
    const int end = static_cast<int>((static_cast<long>(k + 1) * size + blocks - 1) / blocks);  // exclusive
    for (int x = std::max(0, begin - overlap); x < std::min(size, end + overlap); ++x)
      out[x] = {std::min(out[x][0], k), std::max(out[x][1], k)};
  }
  return out;
}

}  // namespace

DepthCalibration::DepthCalibration(int width, int height, int blocks_x, int blocks_y, int degree, int overlap_px,
                                   int min_samples)
    : width_(width), height_(height), blocks_x_(blocks_x), blocks_y_(blocks_y), degree_(degree),
      overlap_px_(overlap_px), min_samples_(min_samples) {
  KINSIM_THROW_UNLESS(width > 0 && height > 0 && blocks_x >= 1 && blocks_y >= 1 && blocks_x <= width && blocks_y <= height,
                      "depth calibration: ", blocks_x, " x ", blocks_y, " blocks on a ", width, " x ", height, " image");
  KINSIM_THROW_UNLESS((degree == 1 || degree == 2) && overlap_px >= 0 && min_samples >= 3,
                      "depth calibration: degree ", degree, ", overlap ", overlap_px, " px, ", min_samples, " samples per block");
  sums_.resize(static_cast<size_t>(blocks_x) * blocks_y);
  blocks_of_u_ = BlocksOf(width, blocks_x, overlap_px);
  blocks_of_v_ = BlocksOf(height, blocks_y, overlap_px);
}

void DepthCalibration::Add(const Image<float>& measured, const Image<float>& truth) {
  KINSIM_THROW_UNLESS(measured.width() == width_ && measured.height() == height_ && truth.width() == width_ &&
                          truth.height() == height_,
                      "depth calibration: a ", measured.width(), " x ", measured.height(), " capture for a ", width_, " x ",
                      height_, " sensor");
  for (int v = 0; v < height_; ++v) {
    const auto [by0, by1] = blocks_of_v_[v];
    for (int u = 0; u < width_; ++u) {
      const double z = measured(u, v), t = truth(u, v);
      if (z <= 0 || t <= 0) continue;
      const double z2 = z * z, e = z - t;
      const auto [bx0, bx1] = blocks_of_u_[u];
      for (int by = by0; by <= by1; ++by)
        for (int bx = bx0; bx <= bx1; ++bx) {
          Sums& s = sums_[static_cast<size_t>(by) * blocks_x_ + bx];
          s.ata[0] += z2 * z2, s.ata[1] += z2 * z, s.ata[2] += z2, s.ata[3] += z2, s.ata[4] += z, s.ata[5] += 1;
          s.atb[0] += z2 * e, s.atb[1] += z * e, s.atb[2] += e;
          s.z_min = std::min(s.z_min, z), s.z_max = std::max(s.z_max, z);
          ++s.n;
        }
      ++samples_;
    }
  }
}

void DepthCalibration::Fit() {
  // Each block's coefficients, then per pixel by bilinear interpolation between block centres.
  std::vector<Eigen::Vector3d> coef(sums_.size(), Eigen::Vector3d::Zero());
  for (size_t k = 0; k < sums_.size(); ++k) {
    const Sums& s = sums_[k];
    if (s.n < static_cast<size_t>(min_samples_)) continue;
    Eigen::Matrix3d m;
    m << s.ata[0], s.ata[1], s.ata[2], s.ata[1], s.ata[3], s.ata[4], s.ata[2], s.ata[4], s.ata[5];
    const Eigen::Vector3d rhs(s.atb[0], s.atb[1], s.atb[2]);
    if (degree_ == 2 && s.z_max - s.z_min > 0.5) {  // depths spread enough for a quadratic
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

namespace {

struct NoOptions {
  std::vector<ParamField> Fields() { return {}; }
  void Check() const {}
};

/// No correction: the device's depth as it comes.
class NoCalibration final : public DepthCalibrator {
 public:
  explicit NoCalibration(const NoOptions&) {}
  DepthCalibration Fit(int, int, const std::vector<DepthCapture>&) override { return {}; }
};

class BlockCalibration final : public DepthCalibrator {
 public:
  explicit BlockCalibration(const CalibOptions& o) : o_(o) {}
  DepthCalibration Fit(int width, int height, const std::vector<DepthCapture>& captures) override {
    if (width <= 0 || height <= 0 || captures.empty()) return {};  // nothing to fit: the identity
    DepthCalibration calibration(width, height, o_.blocks_x, o_.blocks_y, o_.degree, o_.overlap_px, o_.min_samples);
    for (const DepthCapture& c : captures) calibration.Add(*c.measured, *c.truth);
    calibration.Fit();
    return calibration;
  }

 private:
  CalibOptions o_;
};

}  // namespace

void RegisterCalib(Registry& registry) {
  AddVariant<DepthCalibrator, NoCalibration>(registry, "calib.none", "no correction: the device's raw depth", NoOptions{});
  CalibOptions global;
  global.blocks_x = global.blocks_y = 1;
  global.overlap_px = 0;
  global.degree = 1;
  AddVariant<DepthCalibrator, BlockCalibration>(registry, "calib.global_linear",
                                                "one linear function of the measured depth over the whole image (Fig. 7b)",
                                                global);
  global.degree = 2;
  AddVariant<DepthCalibrator, BlockCalibration>(registry, "calib.global_quadratic",
                                                "one quadratic of the measured depth over the whole image (Fig. 7c)", global);
  AddVariant<DepthCalibrator, BlockCalibration>(
      registry, "calib.regional_quadratic",
      "a quadratic per block of 20 x 15, each fitted with 16 px of its neighbours, interpolated (seed 001, Fig. 7d)",
      CalibOptions{});
}

}  // namespace kinsim::algorithms
