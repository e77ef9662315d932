#pragma once
/// The Kinect v1 model: intrinsics of the IR (depth) and RGB cameras, the projector offset,
/// range limits. Defaults are KINECT.md's `model: kinect_v1`; every field can be overridden in
/// a scenario sensor's `params`.
///
/// Frames: each camera frame is OpenCV's (x right, y down, z forward). The depth image belongs
/// to the IR camera; the projector sits at +baseline_m along its x axis, the RGB camera at
/// rgb_offset_m along it, both with the IR camera's orientation.

#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace kinsim::sim {

/// Pinhole intrinsics. Pixel (u, v) has its centre at integer coordinates; u right, v down.
struct Intrinsics {
  int width = 640;
  int height = 480;
  double fx = 580.0;  // px
  double fy = 580.0;  // px
  double cx = 319.5;  // px
  double cy = 239.5;  // px

  /// Pixel coordinates of a point in this camera's frame (z > 0).
  Eigen::Vector2d Project(const Eigen::Vector3d& p_camera) const {
    return {fx * p_camera.x() / p_camera.z() + cx, fy * p_camera.y() / p_camera.z() + cy};
  }
  /// The camera-frame point at depth z (along the optical axis) seen at pixel (u, v).
  Eigen::Vector3d Unproject(double u, double v, double z) const {
    return {(u - cx) / fx * z, (v - cy) / fy * z, z};
  }
};

struct KinectParams {
  Intrinsics depth{640, 480, 580.0, 580.0, 319.5, 239.5};  // IR camera
  Intrinsics rgb{640, 480, 525.0, 525.0, 319.5, 239.5};    // RGB camera
  double baseline_m = 0.075;     // projector offset along the IR camera's +x axis, m, > 0
  double rgb_offset_m = -0.025;  // RGB camera offset along the IR camera's x axis, m
  double depth_min_m = 0.8;      // nearest valid depth, m (near_mode: 0.4)
  double depth_max_m = 4.0;      // farthest valid depth, m (near_mode: 3.0)
  bool near_mode = false;        // switches the range defaults to 0.4-3.0 m
  bool shadow = true;            // projector shadow: points the projector cannot see return 0
  int disparity_subpixel = 8;    // disparity is reported in 1/8-px steps

  /// Throws InputError naming the field and value when a value is out of range.
  void Check() const;

  /// Disparity constant f*b in px*m: d = fb / z.
  double FocalBaseline() const { return depth.fx * baseline_m; }

  /// Poses of the three optical centres, given the IR camera's pose.
  Eigen::Isometry3d WorldFromProjector(const Eigen::Isometry3d& world_from_depth) const;
  Eigen::Isometry3d WorldFromRgb(const Eigen::Isometry3d& world_from_depth) const;
};

}  // namespace kinsim::sim
