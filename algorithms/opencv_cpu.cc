#include "algorithms/opencv_cpu.h"

#include <opencv2/core/utility.hpp>

namespace kinsim::algorithms {

void PinOpenCvCpu() {
  static const bool pinned = [] {
    cv::setUseOptimized(false);
    return true;
  }();
  (void)pinned;
}

}  // namespace kinsim::algorithms
