#pragma once
/// What the OpenCV variants share: OpenCV's CPU dispatch, pinned (the same scenario and seed
/// give the same numbers on every x86-64 machine), and a frame's colour as a cv::Mat.

#include <opencv2/core.hpp>

#include "algorithms/frame.h"

namespace kinsim::algorithms {

/// Makes OpenCV run its baseline (SSE2/SSE3) code paths instead of the AVX2 / AVX-512 ones it
/// picks by the CPU at run time (cv::setUseOptimized(false)): the dispatched float kernels (for
/// example cvtColor's RGB -> Lab on CV_32F) use FMA where the CPU has it and differ in the last
/// bit from the baseline ones. Idempotent and thread-safe; every variant that calls OpenCV
/// calls it on construction.
void PinOpenCvCpu();

/// An RGB image as a CV_8UC3 header over its pixels (no copy; RGB order).
inline cv::Mat RgbMat(const Image<Rgb8>& rgb) {
  return cv::Mat(rgb.height(), rgb.width(), CV_8UC3, const_cast<Rgb8*>(rgb.data()));
}
/// The frame's RGB image, likewise.
inline cv::Mat RgbMat(const RgbdFrame& frame) { return RgbMat(frame.rgb); }

}  // namespace kinsim::algorithms
