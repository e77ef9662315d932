#pragma once
/// Task `colorseg`: the depth pixels of an object of known colour (seed 003, Sec. III-A):
/// colour distance in CIE Lab (or a hue window), then isolated points removed.

#include <vector>

#include "algorithms/frame.h"
#include "algorithms/registry.h"

namespace kinsim::algorithms {

struct ColorSegResult {
  std::vector<int> pixels;  // depth pixels, v * width + u, ascending
};

class ColorSegmenter : public Algorithm {
 public:
  static constexpr const char* kTask = "colorseg";
  /// The depth pixels whose colour (through the RGB-to-depth registration) matches `reference`.
  virtual ColorSegResult Segment(const RgbdFrame& frame, const Rgb8& reference) = 0;
};

struct ColorSegOptions {
  double max_delta_e = 18;
  double max_hue_deg = 12;
  int min_saturation = 50;
  double outlier_radius_m = 0.02;
  int min_neighbours = 4;
  int space = 0;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

void RegisterColorSeg(Registry& registry);

}  // namespace kinsim::algorithms
