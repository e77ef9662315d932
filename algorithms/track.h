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
  int hue_bins = 30;              // hue histogram bins, 2..180
  int min_saturation = 60;        // pixels below (0..255) are excluded, as the seed does
  int min_value = 40;             // darker pixels are excluded (0..255)
  int max_iterations = 10;        // mean-shift iterations per frame, >= 1
  double min_backprojection = 0.08;  // mean back-projection in the window below which the target is lost, [0, 1]
  double min_point_weight = 0.25;    // 3D: depth pixels whose hue scores below are ignored, [0, 1]
  int smoothing = 0;              // 0 none, 1 constant-acceleration Kalman on the 3D position (set by variant)
  double process_noise = 0.003;     // Kalman: jerk spectral density (m^2/s^5), > 0
  double gate = 6.0;                // Kalman: normalised innovation (sigmas) beyond which motion restarts, > 0
  double measurement_noise_m = 0.003;  // Kalman: 3D measurement sigma (m), > 0
  double impact = 2.0;              // Kalman: sigmas above the prediction against gravity that make a bounce, > 0

  std::vector<ParamField> Fields();
  void Check() const;
};

void RegisterTrack(Registry& registry);

}  // namespace kinsim::algorithms
