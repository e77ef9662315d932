#pragma once
/// The pinhole camera, one type for the simulator and the algorithms: OpenCV's frame (x right,
/// y down, z forward); pixel (u, v) has its centre at integer coordinates.

#include <Eigen/Core>

namespace kinsim {

struct PinholeCamera {
  int width = 640;
  int height = 480;
  double fx = 580.0, fy = 580.0;  // px
  double cx = 319.5, cy = 239.5;  // px

  /// The camera-frame point at depth z (along the optical axis) seen at pixel (u, v), in
  /// float: the algorithms' per-pixel path.
  Eigen::Vector3f Unproject(int u, int v, float z) const {
    return {static_cast<float>((u - cx) / fx) * z, static_cast<float>((v - cy) / fy) * z, z};
  }
  /// The same in double, at any (sub)pixel.
  Eigen::Vector3d Unproject3d(double u, double v, double z) const { return {(u - cx) / fx * z, (v - cy) / fy * z, z}; }
  /// Pixel coordinates of a camera-frame point (z > 0).
  Eigen::Vector2d Project(const Eigen::Vector3d& p) const { return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy}; }
  /// The same view on a grid s times finer: pixel u covers samples s u .. s u + s - 1.
  PinholeCamera Supersampled(int s) const {
    return {width * s, height * s, fx * s, fy * s, (cx + 0.5) * s - 0.5, (cy + 0.5) * s - 0.5};
  }
};

}  // namespace kinsim
