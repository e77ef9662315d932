#pragma once
/// The depth (IR) camera by ray casting with Embree 3: z depth, instance labels, normals and
/// the projector shadow, in coherent 8-wide packets, rows spread over TBB.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/image.h"
#include "sim/scenario.h"
#include "sim/skin.h"

namespace kinsim::sim {

/// The ideal depth render of one sensor, every image in the IR camera's pixel grid.
struct DepthRender {
  /// z depth along the optical axis (m), not ray length; 0 = no return: nothing hit, outside
  /// [depth_min_m, depth_max_m], or (when params.shadow) in the projector's shadow.
  Image<float> depth_m;
  /// Instance label of the first surface on the pixel's ray (objects[i] is i + 1), whether or
  /// not it returned depth; 0 = nothing hit.
  Image<uint16_t> label;
  /// Unit surface normal in the IR camera frame, turned towards the camera; zero where
  /// nothing was hit.
  Image<Eigen::Vector3f> normal_camera;
  /// 1 where the surface is hit but the projector cannot see it.
  Image<uint8_t> shadowed;
  /// IR irradiance from the other sensors' projectors at each returned point, in the units of
  /// the own return (rho cos(theta) / r^2, 1/m^2); empty unless OtherProjectors filled it.
  Image<float> ir_other;
};

/// The Embree ISA every device is created with: KINSIM_EMBREE_ISA if set, else avx2 where the
/// CPU has AVX2 and FMA, else sse4.2 (pinned so that results do not depend on the CPU; see the
/// README). Throws InputError for a KINSIM_EMBREE_ISA other than sse4.2, avx, avx2, avx512.
std::string EmbreeIsa();

/// How moving objects are updated each frame.
enum class MotionMode {
  kInstances,        // one Embree scene per object, instanced with a per-frame transform
  kGeometryUpdates,  // one flat scene; moving objects' vertices rewritten and refitted
};

class RayScene {
 public:
  /// Builds the Embree device and BVHs of every object. Throws RuntimeError on Embree errors.
  explicit RayScene(const Scenario& scenario, MotionMode mode = MotionMode::kInstances);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  /// Moves every object to its pose at time t (s), poses every skinned object's mesh (linear
  /// blend skinning; its BVH is rebuilt) and commits the scene.
  void SetTime(double t);

  /// Renders the ideal depth of `sensor` at the current time into `out` (resized as needed).
  void Render(const SensorSpec& sensor, DepthRender* out) const;

  /// Fills out->ir_other for the sensor `sensors[self]` of a rendered `out`: for every
  /// returned pixel, the IR the other sensors' projectors shine on its surface point (inside
  /// their frusta and not shadowed), rho cos(theta_o) / r_o^2 summed over them.
  void OtherProjectors(const std::vector<SensorSpec>& sensors, size_t self, DepthRender* out) const;

  /// Casts the same primary and shadow rays as Render and only counts returns: the cost of
  /// Embree alone, the reference of the render benchmark.
  size_t CastBare(const SensorSpec& sensor) const;

  /// world_from_object of every object at the current time.
  const std::vector<Eigen::Isometry3d>& world_from_object() const { return poses_; }
  /// Every skinned object's vertices at the current time (object frame); empty for rigid ones.
  const std::vector<PosedMesh>& posed_meshes() const { return posed_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Eigen::Isometry3d> poses_;
  std::vector<PosedMesh> posed_;
};

}  // namespace kinsim::sim
