#pragma once
/// The colour camera by rasterizing with OSMesa (software OpenGL, no display): Lambert plus
/// ambient shading under the scenario's lights (their colours, scaled by its light level), vertex
/// colours and textures, and a label image, a skin mask and z-buffer depth in the same pixel grid.

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "core/image.h"
#include "sim/kinect.h"
#include "sim/scenario.h"
#include "sim/skin.h"

namespace kinsim::sim {

struct RgbRender {
  Image<Rgb8> rgb;          // 8-bit colour, row 0 at the top
  Image<uint16_t> label;    // instance label per pixel (objects[i] is i + 1), 0 = background
  Image<float> depth_m;     // z depth from the z-buffer (m), 0 = background
  /// 255 where the pixel shows skin (Material::skin, a dressed human's skin region), else 0;
  /// rendered only when the scenario HasSkin(), else empty.
  Image<uint8_t> skin;
};

class RgbRenderer {
 public:
  /// Creates the offscreen GL context and uploads every object's meshes and textures.
  /// Throws RuntimeError when OSMesa cannot create a context.
  explicit RgbRenderer(const Scenario& scenario);
  ~RgbRenderer();
  RgbRenderer(const RgbRenderer&) = delete;
  RgbRenderer& operator=(const RgbRenderer&) = delete;

  /// Renders what a pinhole camera `k` at `world_from_camera` (OpenCV frame) sees with the
  /// objects at `world_from_object`, each pixel's colour the mean of `supersample` x
  /// `supersample` samples (odd; labels and depth are the centre sample's), every light times the
  /// scenario's light level and `exposure` (the camera's gain). Call from one thread at a time.
  void Render(const PinholeCamera& k,
              const Eigen::Isometry3d& world_from_camera,
              const std::vector<Eigen::Isometry3d>& world_from_object,
              RgbRender* out,
              int supersample = 1,
              double exposure = 1.0);

  /// Replaces the vertices and normals of every skinned object by `posed` (RayScene's
  /// posed_meshes(); entries of rigid objects are empty and ignored).
  void UpdateMeshes(const std::vector<PosedMesh>& posed);

  /// OpenGL projection matrix (column-major use) for intrinsics k such that pixel centres
  /// land on OpenCV's integer pixel coordinates; near/far planes in m.
  static Eigen::Matrix4d Projection(const PinholeCamera& k, double near_m, double far_m);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kinsim::sim
