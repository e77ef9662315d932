#pragma once
/// Task `dynamic`: boxes around what moves in the colour stream (seed 000, Sec. V).

#include <vector>

#include "algorithms/frame.h"
#include "algorithms/registry.h"

namespace kinsim::algorithms {

struct DynamicResult {
  std::vector<PixelBox> boxes;  // RGB camera pixels, largest first
};

class DynamicDetector : public Algorithm {
 public:
  static constexpr const char* kTask = "dynamic";
  /// Called on consecutive frames of one sequence; the first frame may give no box.
  virtual DynamicResult Detect(const RgbdFrame& frame) = 0;
};

struct DynamicOptions {
  int threshold = 25;        // grey-level (framediff) or Mahalanobis^2 (mog2) change threshold, >= 1
  int erode_iterations = 1;  // 3x3 erosions of the change mask, >= 0
  int dilate_iterations = 2; // 3x3 dilations after erosion (joins a blob's pieces), >= 0
  int min_area_px = 150;     // smaller blobs are ignored, >= 1
  int history = 60;          // mog2: frames of background history, >= 1
  int max_boxes = 4;         // largest blobs reported, >= 1

  std::vector<ParamField> Fields();
  void Check() const;
};

void RegisterDynamic(Registry& registry);

}  // namespace kinsim::algorithms
