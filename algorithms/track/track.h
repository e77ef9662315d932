#pragma once
/// Task `track`: follow one object in the colour stream from an initial box, and give its 3D
/// position from the depth under it (seed 000, Sec. V).

#include <Eigen/Core>

#include "algorithms/frame.h"
#include "algorithms/registry.h"

namespace kinsim::algorithms {

struct TrackState {
  bool valid = false;   // false: the target is lost in this frame
  PixelBox box;         // RGB camera
  bool has_position = false;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // depth camera frame
};

class Tracker : public Algorithm {
 public:
  static constexpr const char* kTask = "track";
  /// Starts on `frame` with the target inside `box` (RGB pixels); an empty or outside box
  /// gives a tracker that reports lost.
  virtual TrackState Start(const RgbdFrame& frame, const PixelBox& box) = 0;
  /// The target in the next frame of the sequence.
  virtual TrackState Update(const RgbdFrame& frame) = 0;
};

struct TrackOptions {
  int hue_bins = 30;
  int min_saturation = 60;
  int min_value = 40;
  int max_iterations = 10;
  double min_backprojection = 0.08;
  double min_point_weight = 0.25;
  int smoothing = 0;
  double process_noise = 0.003;
  double gate = 6.0;
  double measurement_noise_m = 0.003;
  double impact = 2.0;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

void RegisterTrack(Registry& registry);

}  // namespace kinsim::algorithms
