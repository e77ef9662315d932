#pragma once
/// Task `figureground`: the heavy, stationary object a person shows the robot by waving an arm
/// over it (seed 002, Sec. 2.1, Figs. 1-3): figure-ground segregation where motion cannot help.
///  - figureground.arm_wave, the seed: the periodic skin points (periodicity.stft's detector)
///    give the arm; the trajectories of its endpoint (the periodic points swinging widest) are
///    the seeds; a colour segmentation (Felzenszwalb and Huttenlocher's graph segmentation,
///    OpenCV ximgproc) of the stationary image (the first frame, before the arm comes, as the
///    seed's step 1; or the per-pixel median of the sequence); the object's template is the
///    union of the colour regions (but those larger than `max_region` of the image: the room) the
///    trajectories cross, each region filled from its seeds with 8-connectivity; every wave of
///    the sequence adds its regions (segmentations close in time and space merge).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "algorithms/frame.h"
#include "algorithms/periodicity/periodicity.h"
#include "algorithms/registry.h"

namespace kinsim::algorithms {

struct FigureGroundResult {
  Image<uint8_t> mask;                     // 255 = the object, RGB camera pixels
  std::vector<Eigen::Vector2f> seeds;      // the endpoint trajectories' samples used
};

class FigureGround : public Algorithm {
 public:
  static constexpr const char* kTask = "figureground";
  /// Called on consecutive frames of one waving sequence.
  virtual void Frame(const RgbdFrame& frame) = 0;
  /// The object's template from the frames so far (empty mask before any frame).
  virtual FigureGroundResult Result() = 0;
};

struct FigureGroundOptions {
  double sigma = 0.5;         // graph segmentation: Gaussian smoothing before (px)
  double k = 300;             // graph segmentation: the scale of its threshold (larger: bigger regions)
  int min_size = 20;          // graph segmentation: smaller regions are merged (px)
  double endpoint = 0.5;      // periodic points swinging at least this share of the widest are the endpoint's
  double min_share = 0.02;    // a region enters the template when it holds this share of the seeds
  double max_region = 0.25;   // regions larger than this share of the image are the room (walls, floor)
  int still = 0;              // the stationary image: 0 the first frame (before the arm), 1 the median
  int median_stride = 3;      // every n-th frame enters the stationary image's median
  int median_frames = 40;     // at most this many (the newest)

  std::vector<ParamField> Fields();
  void Check() const;
};

/// The union of the 8-connected regions of `labels` (w x h, one id per pixel) that hold at least
/// `min_count` of `seeds` (pixel positions, rounded) and at most `max_pixels` pixels: 255 inside,
/// 0 elsewhere.
Image<uint8_t> FillRegions(const std::vector<int>& labels, int w, int h, const std::vector<Eigen::Vector2f>& seeds,
                           int min_count, long max_pixels = -1);

void RegisterFigureGround(Registry& registry);

}  // namespace kinsim::algorithms
