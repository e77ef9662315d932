#pragma once
/// Task `calib`: a device's depth-bias correction, fitted on captures of targets of known
/// depth (seed 001, Sec. 3.1 and Fig. 7). The image is split into blocks (20 x 15 in the seed,
/// one block for a global fit) and in each a polynomial of the measured depth,
/// e(z) = a z^2 + b z + c (quadratic) or b z + c (linear), is fitted by least squares to the
/// error against the truth. A block's fit takes the samples within `overlap_px` of it too (the
/// seed's 16 px, for smooth coefficients across blocks). The correction interpolates the
/// blocks' coefficients bilinearly between block centres and subtracts e(z) from each
/// measured depth. Seed 001's Fig. 7 finds the regional quadratic better than a global linear
/// or quadratic fit.

#include <array>
#include <vector>

#include "algorithms/frame.h"
#include "algorithms/registry.h"
#include "core/checkerboard.h"
#include "core/image.h"

namespace kinsim::algorithms {

/// How a calibration is fitted.
struct CalibOptions {
  int blocks_x = 20;
  int blocks_y = 15;
  int degree = 2;
  int overlap_px = 16;
  int min_samples = 10;
  int borrow_rings = 0;
  double min_span_m = 0;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

/// A fitted (or identity) correction of one device's depth.
class DepthCalibration {
 public:
  DepthCalibration() = default;
  /// An empty calibration of a width x height device, fitted as `options` say (checked).
  DepthCalibration(int width, int height, const CalibOptions& options);

  /// Adds one capture: each pixel measured (> 0) where the truth (> 0) is known.
  void Add(const Image<float>& measured, const Image<float>& truth);
  /// Adds one sample: pixel (u, v) measured `measured` where the truth is `truth` (m, both > 0),
  /// its squared error weighted by `weight` (> 0) in its blocks' least squares.
  void AddSample(int u, int v, double measured, double truth, double weight = 1.0);
  /// Solves each block's polynomial; a block whose samples span too few distances for its
  /// degree gets the linear or constant fit its data allow (0 without data). A block with fewer
  /// than min_samples, or whose depths span less than min_span_m, borrows the samples of the
  /// blocks around it, one ring at a time, up to borrow_rings rings (sparse targets such as a
  /// checkerboard's corners leave blocks short). Beyond the depths its fit spans a correction
  /// holds its value at the span's end rather than extrapolate.
  void Fit();
  /// Corrects measured depths in place (0 stays 0). Identity before Fit.
  void Apply(Image<float>* depth) const;
  bool fitted() const { return !a_.empty(); }
  /// Samples added so far (a sample in the overlap of several blocks counts once).
  size_t samples() const { return samples_; }

 private:
  int width_ = 0, height_ = 0;
  CalibOptions o_;
  // Per block: the normal equations of (z^2, z, 1) against the error, upper triangle + rhs.
  struct Sums {
    std::array<double, 6> ata{};  // phi phi^T for phi = (z^2, z, 1): entries 00 01 02 11 12 22
    std::array<double, 3> atb{};
    double z_min = 1e30, z_max = 0;
    size_t n = 0;
    void operator+=(const Sums& o);
  };
  void Accumulate(int u, int v, double measured, double truth, double weight = 1.0);  // AddSample, unchecked

  std::vector<Sums> sums_;
  std::vector<std::array<int, 2>> blocks_of_u_, blocks_of_v_;  // [first, last] block whose (extended) range holds u / v
  Image<float> a_, b_, c_;  // per pixel, interpolated
  Image<float> lo_, hi_;    // per pixel: the measured depths the fit spans, beyond which it holds
  size_t samples_ = 0;
};

/// One capture for a calibration: the device's measured depth and the true depth of the target
/// (0 where unknown).
struct DepthCapture {
  const Image<float>* measured = nullptr;
  const Image<float>* truth = nullptr;
};

/// One device's calibration. A variant fits on dense captures of flat walls of known depth
/// (Fit's captures), or on the device's own frames of a checkerboard waved before it
/// (AddView), as seed 001 does; each ignores the other input.
class DepthCalibrator : public Algorithm {
 public:
  static constexpr const char* kTask = "calib";
  /// One frame of the device with `board` (its printed geometry) somewhere in view, or not.
  virtual void AddView(const RgbdFrame& frame, const Checkerboard& board) {}
  /// Fits a correction for a width x height device from its captures (each that size) or the
  /// views added; the identity when there is no image or nothing to fit on.
  virtual DepthCalibration Fit(int width, int height, const std::vector<DepthCapture>& captures) = 0;
};

/// A checkerboard's inner corners found in an RGB image (OpenCV's findChessboardCorners, then
/// cornerSubPix), in Checkerboard::InnerCorners order or its reverse; empty when the board is
/// not found whole.
std::vector<Eigen::Vector2f> FindBoardCorners(const Image<Rgb8>& rgb, const Checkerboard& board);

void RegisterCalib(Registry& registry);

}  // namespace kinsim::algorithms
