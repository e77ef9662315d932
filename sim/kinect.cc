#include "sim/kinect.h"

#include <cmath>

#include "core/check.h"

namespace kinsim::sim {
namespace {

void CheckIntrinsics(const PinholeCamera& k, const char* name) {
  KINSIM_THROW_UNLESS(k.width > 0 && k.width <= 8192, name, "_width must be in 1..8192, got ",
                      k.width);
  KINSIM_THROW_UNLESS(k.height > 0 && k.height <= 8192, name, "_height must be in 1..8192, got ",
                      k.height);
  KINSIM_THROW_UNLESS(std::isfinite(k.fx) && k.fx > 0, name, "_fx must be > 0, got ", k.fx);
  KINSIM_THROW_UNLESS(std::isfinite(k.fy) && k.fy > 0, name, "_fy must be > 0, got ", k.fy);
  KINSIM_THROW_UNLESS(std::isfinite(k.cx), name, "_cx must be finite, got ", k.cx);
  KINSIM_THROW_UNLESS(std::isfinite(k.cy), name, "_cy must be finite, got ", k.cy);
}

}  // namespace

void KinectParams::Check() const {
  CheckIntrinsics(depth, "depth");
  CheckIntrinsics(rgb, "rgb");
  KINSIM_THROW_UNLESS(std::isfinite(baseline_m) && baseline_m > 0,
                      "baseline_m must be > 0, got ", baseline_m);
  KINSIM_THROW_UNLESS(std::isfinite(rgb_offset_m), "rgb_offset_m must be finite, got ",
                      rgb_offset_m);
  KINSIM_THROW_UNLESS(std::isfinite(depth_min_m) && depth_min_m > 0,
                      "depth_min_m must be > 0, got ", depth_min_m);
  KINSIM_THROW_UNLESS(std::isfinite(depth_max_m) && depth_max_m > depth_min_m &&
                          depth_max_m <= 65.0,
                      "depth_max_m must be in (depth_min_m, 65], got ", depth_max_m);
  KINSIM_THROW_UNLESS(disparity_subpixel >= 1 && disparity_subpixel <= 64,
                      "disparity_subpixel must be in 1..64, got ", disparity_subpixel);
  KINSIM_THROW_UNLESS(window_px >= 1 && window_px % 2 == 1 && window_px <= 31,
                      "window_px must be odd in 1..31, got ", window_px);
  KINSIM_THROW_UNLESS(speckle_search_px >= 4 && speckle_search_px <= 256,
                      "speckle_search_px must be in 4..256, got ", speckle_search_px);
}

Eigen::Isometry3d KinectParams::WorldFromProjector(const Eigen::Isometry3d& world_from_depth) const {
  return world_from_depth * Eigen::Translation3d(baseline_m, 0, 0);
}

Eigen::Isometry3d KinectParams::WorldFromRgb(const Eigen::Isometry3d& world_from_depth) const {
  return world_from_depth * Eigen::Translation3d(rgb_offset_m, 0, 0);
}

}  // namespace kinsim::sim
