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
  int threshold = 25;
  int erode_iterations = 1;
  int dilate_iterations = 2;
  int min_area_px = 150;
  int history = 60;
  int max_boxes = 4;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

void RegisterDynamic(Registry& registry);

}  // namespace kinsim::algorithms
