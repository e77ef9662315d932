#pragma once
/// Task `planes`: background planes (walls, floor: large surfaces, seen within 80 degrees, with
/// nothing seen behind them) of one depth frame.

#include <vector>

#include <Eigen/Core>

#include "algorithms/frame.h"
#include "algorithms/registry.h"

namespace kinsim::algorithms {

struct Plane {
  /// (n, d) with n·p + d = 0 for camera-frame points p (m); n is unit and faces the camera
  /// (d > 0, the plane's distance from the camera centre).
  Eigen::Vector4d coefficients = Eigen::Vector4d::Zero();
  std::vector<int> pixels;  // its depth pixels, v * width + u, ascending
  double area_m2 = 0;       // surface area covered by those pixels
};

struct PlanesResult {
  std::vector<Plane> planes;  // in extraction order (largest support first)
};

class PlaneSegmenter : public Algorithm {
 public:
  static constexpr const char* kTask = "planes";
  /// Finds the planes of `frame`'s depth; an empty or invalid depth gives no plane.
  virtual PlanesResult Segment(const RgbdFrame& frame) = 0;
};

/// Repeated sample-consensus plane extraction on a voxel-grid cloud (seed 000, Sec. III).
struct PlanesOptions {
  double voxel_size_m = 0.01;
  double distance_threshold_m = 0.03;
  int max_iterations = 300;
  double min_area_m2 = 0.25;
  int max_planes = 6;
  int min_inliers = 400;
  int max_sample_points = 6000;
  int method = 0;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

void RegisterPlanes(Registry& registry);

namespace internal {
/// The voxel cloud of a frame and which voxels lie on accepted background planes.
struct PlaneExtraction {
  PixelCloud cloud;
  VoxelCloud voxels;
  std::vector<int> plane_of_voxel;  // -1 none, else index into planes
  PlanesResult result;
};
PlaneExtraction ExtractPlanes(const RgbdFrame& frame, const PlanesOptions& options);
/// The depth pixels of each set of voxels (`set_of_voxel`: -1 none, else 0..sets-1), ascending.
std::vector<std::vector<int>> PixelsOfVoxelSets(const PlaneExtraction& ex, const std::vector<int>& set_of_voxel, int sets);
}  // namespace internal

}  // namespace kinsim::algorithms
