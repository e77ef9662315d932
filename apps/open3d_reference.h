#pragma once
/// Open3D 0.16's ScalableTSDFVolume (Debian's libopen3d-dev) as fusion's reference: the bench's
/// timed entries, fed the same depth maps as kinsim's TsdfVolume, and `fusion.open3d`, a
/// variant of the fusion task for a registry of one's own (the accuracy test scores it beside
/// fusion.tsdf on the same frames). Built when CMake finds Open3D; otherwise Available() is
/// false, the bench leaves the Open3D entries out and RegisterOpen3dFusion adds nothing. Not in
/// the global registry: a baseline must not depend on what the machine has installed.

#include <memory>

#include <Eigen/Geometry>

#include "algorithms/registry.h"
#include "core/camera.h"
#include "core/image.h"

namespace kinsim::harness {

class Open3dTsdf {
 public:
  static bool Available();
  /// Open3D's volume with kinsim's voxel and truncation, no colour (RuntimeError without Open3D).
  Open3dTsdf(double voxel_m, double truncation_m, double depth_max_m);
  ~Open3dTsdf();
  /// A depth map converted once into Open3D's RGBD image (outside the timed integration).
  class Frame;
  std::shared_ptr<const Frame> Convert(const Image<float>& depth_m) const;
  /// Fuses a converted frame: Open3D's extrinsic is depth_from_world, its intrinsics `camera`'s.
  void Integrate(const Frame& frame, const PinholeCamera& camera, const Eigen::Isometry3d& world_from_depth);
  /// Open3D's marching cubes over the whole volume: the triangle count.
  size_t MeshTriangles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Adds `fusion.open3d` (options voxel_m, truncation_m, depth_max_m as fusion.tsdf's; colour
/// registered the same way; no static model) when Open3D is built in.
void RegisterOpen3dFusion(algorithms::Registry& registry);

}  // namespace kinsim::harness
