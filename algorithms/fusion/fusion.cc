#include "algorithms/fusion/fusion.h"

#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "algorithms/buckets.h"

namespace kinsim::algorithms {

std::vector<ParamField> VolumeFields(TsdfOptions& v) {
  return {{"voxel_m", &v.voxel_m, "voxel edge (m)", InOpenClosed(0, 1)},
          {"truncation_m", &v.truncation_m, "|signed distance| kept (m), at least voxel_m", InOpenClosed(0, 1)},
          {"max_weight", &v.max_weight, "a voxel's weight cap (frames): beyond it a running average", AtLeast(1)},
          {"min_weight", &v.min_weight, "weight every corner of a marching cube needs for a surface, at most max_weight", Above(0)},
          {"depth_max_m", &v.depth_max_m, "farther depth pixels are not fused (m)", Above(0)},
          {"max_incidence_deg", &v.max_incidence_deg, "pixels seeing their surface more steeply weigh steep_weight (90: none)",
           InOpenClosed(0, 90)},
          {"steep_weight", &v.steep_weight, "the weight of a steep pixel's observation", InOpenClosed(0, 1)}};
}

std::vector<ParamField> TsdfFusionOptions::Fields() {
  std::vector<ParamField> f = VolumeFields(volume);
  f.push_back({"static_skip_m", &static_skip_m, "pixels this close to the static model are not fused (m)", Above(0)});
  return f;
}

namespace {

class TsdfFusion final : public Fusion {
 public:
  explicit TsdfFusion(const TsdfFusionOptions& o) : o_(o), volume_(o.volume) {}

  void SetStaticModel(const std::vector<Eigen::Vector3f>& points) override {
    has_static_ = !points.empty();
    if (has_static_) static_.Build(points, static_cast<float>(o_.static_skip_m));
  }

  void Integrate(const RgbdFrame& frame) override {
    if (frame.depth_m.empty()) return;  // no image: nothing to fuse
    const Image<float>* depth = &frame.depth_m;
    if (has_static_) {
      masked_ = frame.depth_m;
      const Eigen::Matrix3f r = frame.world_from_depth.linear().cast<float>();
      const Eigen::Vector3f t = frame.world_from_depth.translation().cast<float>();
      const float skip2 = static_cast<float>(o_.static_skip_m * o_.static_skip_m);
      tbb::parallel_for(tbb::blocked_range<int>(0, masked_.height(), 8), [&](const tbb::blocked_range<int>& rows) {
        for (int v = rows.begin(); v < rows.end(); ++v) {
          float* row = masked_.row(v);
          for (int u = 0; u < masked_.width(); ++u)
            if (row[u] > 0.f && static_.Nearest(r * frame.depth_camera.Unproject(u, v, row[u]) + t, skip2) >= 0) row[u] = 0.f;
        }
      });
      depth = &masked_;
    }
    const bool colour = !frame.rgb.empty();
    if (colour) RegisterColor(frame, &color_);
    volume_.Integrate(*depth, frame.depth_camera, frame.world_from_depth, colour ? &color_ : nullptr);
  }

  ColoredMesh Mesh() const override { return volume_.ExtractMesh(); }

 private:
  TsdfFusionOptions o_;
  TsdfVolume volume_;
  BucketGrid static_;
  bool has_static_ = false;
  Image<float> masked_;   // the depth with the static model's pixels left out (reused)
  Image<Rgb8> color_;     // the colour registered to the depth (reused)
};

}  // namespace

void RegisterFusion(Registry& registry) {
  AddVariant<Fusion, TsdfFusion>(
      registry, "fusion.tsdf",
      "Curless-Levoy TSDF in hashed 8^3 blocks of 1 cm voxels with colour, grazing pixels down-weighted, marching cubes "
      "(seed 001, Sec. 2.1)",
      TsdfFusionOptions{});
  TsdfFusionOptions uniform;
  uniform.volume.max_incidence_deg = 90;
  AddVariant<Fusion, TsdfFusion>(registry, "fusion.tsdf.uniform",
                                 "fusion.tsdf with every pixel weighing alike, as Open3D's ScalableTSDFVolume does",
                                 uniform);
}

}  // namespace kinsim::algorithms
