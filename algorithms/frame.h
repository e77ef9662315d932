#pragma once
/// What a Kinect user has in one frame: depth and colour with their calibration. Algorithms
/// see this and nothing else of the simulator (never ground truth).

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "core/camera.h"
#include "core/image.h"

namespace kinsim::algorithms {

/// The Kinect's depth step at 1 m (m): 1/8 px of disparity at f = 580 px and a 7.5 cm
/// baseline; at range z it is this times z^2 (3.5 cm at 3.5 m).
constexpr double kKinectDepthStepAt1m = 1.0 / (8 * 580 * 0.075);

/// One frame of one Kinect.
struct RgbdFrame {
  int index = 0;                 // frame number in the sequence
  double time_s = 0;             // capture time (s)
  Image<float> depth_m;          // IR camera, metres, 0 = no return
  Image<Rgb8> rgb;               // RGB camera, row 0 at the top
  PinholeCamera depth_camera;    // intrinsics of depth_m
  PinholeCamera rgb_camera;      // intrinsics of rgb
  Eigen::Isometry3d rgb_from_depth = Eigen::Isometry3d::Identity();  // extrinsics
  /// The accelerometer's reading: the direction of gravity (unit) in the depth camera frame.
  Eigen::Vector3f down = Eigen::Vector3f::UnitY();
  /// The depth camera's pose in the world (the rig's frame), as extrinsic calibration gives it:
  /// p_world = world_from_depth * p_depth.
  Eigen::Isometry3d world_from_depth = Eigen::Isometry3d::Identity();
};

/// One frame of every sensor of a rig (seed 001's ten Kinects), each with its own intrinsics,
/// extrinsics and depth calibration applied, captured at the same time.
struct RigFrame {
  std::vector<RgbdFrame> sensors;
};

/// An axis-aligned box in pixels: [x, x + width) x [y, y + height).
struct PixelBox {
  int x = 0, y = 0, width = 0, height = 0;
  bool empty() const { return width <= 0 || height <= 0; }
  long area() const { return empty() ? 0 : static_cast<long>(width) * height; }
};

/// The valid depth pixels as camera-frame points, with the pixel index (v * width + u) of each.
struct PixelCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<int> pixels;
};
PixelCloud CloudFromDepth(const Image<float>& depth_m, const PinholeCamera& camera);

/// A voxel grid over a PixelCloud: the centroid of each occupied voxel, and for every input
/// point the voxel it fell in. Voxels are ordered by first occurrence (deterministic).
struct VoxelCloud {
  std::vector<Eigen::Vector3f> centroids;
  std::vector<int> voxel_of_point;  // per input point
};
VoxelCloud VoxelGridFilter(const PixelCloud& cloud, float voxel_size_m);

/// The colour of each depth pixel, as the Kinect's registration gives it: the pixel's point
/// seen by the RGB camera through rgb_from_depth (the nearest colour pixel), with no occlusion
/// test; black where the depth has no return or the point falls outside the colour image.
/// `out` is resized to the depth image (its buffer reused).
void RegisterColor(const RgbdFrame& frame, Image<Rgb8>* out);

}  // namespace kinsim::algorithms
