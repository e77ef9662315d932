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
  double voxel_size_m = 0.01;          // voxel grid edge (m), > 0
  double distance_threshold_m = 0.03;  // inlier distance to the plane (m), > 0
  int max_iterations = 300;            // sample-consensus iterations per plane, >= 1
  double min_area_m2 = 0.25;           // planes with less surface in one connected piece are not background, >= 0
  int max_planes = 6;                  // at most this many planes are returned, >= 1
  int min_inliers = 400;               // stop when a plane has fewer inlier voxels, >= 3
  int max_sample_points = 6000;        // sample consensus runs on an even subsample this large, >= 100
  int method = 0;                      // pcl::SAC_RANSAC, SAC_MSAC, ... (set by the variant)

  std::vector<ParamField> Fields();
  void Check() const;  // throws InputError naming the field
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
}  // namespace internal

}  // namespace kinsim::algorithms
