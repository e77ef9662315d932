#pragma once
/// OpenCV's CPU dispatch, pinned: the same scenario and seed give the same numbers on every
/// x86-64 machine.

namespace kinsim::algorithms {

/// Makes OpenCV run its baseline (SSE2/SSE3) code paths instead of the AVX2 / AVX-512 ones it
/// picks by the CPU at run time (cv::setUseOptimized(false)): the dispatched float kernels (for
/// example cvtColor's RGB -> Lab on CV_32F) use FMA where the CPU has it and differ in the last
/// bit from the baseline ones. Idempotent and thread-safe; every variant that calls OpenCV
/// calls it on construction.
void PinOpenCvCpu();

}  // namespace kinsim::algorithms
