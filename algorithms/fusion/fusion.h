#pragma once
/// Task `fusion` (seed 001, Sec. 2.1 and 2.3): a sequence of frames, each with its depth, its
/// colour and where its sensor is (world_from_depth: p_world = world_from_depth * p_depth),
/// fused into one surface of the scene. `fusion.tsdf` fuses them into a TsdfVolume (tsdf.h,
/// where the conventions and thresholds are documented) and meshes it by marching cubes.

#include <vector>

#include <Eigen/Core>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "algorithms/frame.h"
#include "algorithms/fusion/tsdf.h"
#include "algorithms/registry.h"

namespace kinsim::algorithms {

class Fusion : public Algorithm {
 public:
  static constexpr const char* kTask = "fusion";
  /// Surfaces to leave out (seed 001 fuses only what is not the pre-scanned room): depth
  /// pixels whose point lies within the variant's skip distance of one of `points` (world
  /// frame) are not fused. Empty: everything is fused. InputError when the model is too large
  /// for the skip distance.
  virtual void SetStaticModel(const std::vector<Eigen::Vector3f>& points) = 0;
  /// Fuses one frame: its depth at its world_from_depth, with its colour; a frame without a
  /// depth image adds nothing.
  virtual void Integrate(const RgbdFrame& frame) = 0;
  /// The surface fused so far, with its colour.
  virtual ColoredMesh Mesh() const = 0;
};

/// `frame`'s depth into `out` (its buffer reused) with every pixel whose point, in the world
/// frame, `drop` holds for set to 0 (no return): a fusion's leaving out of what it should not
/// fuse. Rows on TBB's threads; `drop(const Eigen::Vector3f&)` is called once per valid pixel.
template <class Drop>
void MaskDepth(const RgbdFrame& frame, const Drop& drop, Image<float>* out) {
  *out = frame.depth_m;
  const Eigen::Matrix3f r = frame.world_from_depth.linear().cast<float>();
  const Eigen::Vector3f t = frame.world_from_depth.translation().cast<float>();
  tbb::parallel_for(tbb::blocked_range<int>(0, out->height(), 8), [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v < rows.end(); ++v) {
      float* row = out->row(v);
      for (int u = 0; u < out->width(); ++u)
        if (row[u] > 0.f && drop(Eigen::Vector3f(r * frame.depth_camera.Unproject(u, v, row[u]) + t))) row[u] = 0.f;
    }
  });
}

/// The volume's options as a variant lists them (fusion.tsdf's, prescan.room's).
std::vector<ParamField> VolumeFields(TsdfOptions& volume);

/// The options of `fusion.tsdf`: the volume's, and the distance to the static model within
/// which a pixel is left out.
struct TsdfFusionOptions {
  TsdfOptions volume;
  /// Pixels within this of the static model along every axis (to a third of it) are left out (m).
  double static_skip_m = 0.03;
  std::vector<ParamField> Fields();
  void Check() const { volume.Check(); }
};

void RegisterFusion(Registry& registry);

}  // namespace kinsim::algorithms
