#include "algorithms/fusion/fusion.h"

#include <algorithm>
#include <cstdint>
#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/check.h"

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

/// The cells of a grid (a third of `skip` wide) within `skip` of a model's points along each
/// axis (a cube about each point, to a cell): occupied cells dilated by three cells, so that a
/// pixel's test is one lookup.
class NearModel {
 public:
  void Build(const std::vector<Eigen::Vector3f>& points, float skip) {
    near_.clear();
    if (points.empty()) return;
    constexpr int kR = 3;
    const float cell = skip / kR;
    Eigen::Vector3f lo = points[0], hi = points[0];
    for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    origin_ = lo - Eigen::Vector3f::Constant(skip + cell);
    inv_cell_ = 1.f / cell;
    const Eigen::Vector3f extent = (hi + Eigen::Vector3f::Constant(skip + cell) - origin_) * inv_cell_;
    KINSIM_THROW_UNLESS(extent.maxCoeff() < 1e5f && extent.prod() < 5e8f, "fusion: a static model ", (hi - lo).transpose(),
                        " m across needs too many cells of ", cell, " m; raise static_skip_m");
    dims_ = extent.array().ceil().cast<int>();
    near_.assign(static_cast<size_t>(dims_.prod()), 0);
    for (const auto& p : points) near_[Index(Cell(p))] = 1;
    // Dilate along each axis by kR cells: a cell is near when its window of 2 kR + 1 holds one.
    for (int axis = 0; axis < 3; ++axis) {
      const int n = dims_[axis];
      const size_t stride = axis == 0 ? 1 : axis == 1 ? static_cast<size_t>(dims_.x()) : static_cast<size_t>(dims_.x()) * dims_.y();
      const size_t lines = near_.size() / n;
      tbb::parallel_for(tbb::blocked_range<size_t>(0, lines, 256), [&](const tbb::blocked_range<size_t>& range) {
        std::vector<uint8_t> line(n);
        for (size_t l = range.begin(); l < range.end(); ++l) {
          // The line's first cell: l enumerates the other two axes.
          const size_t start = axis == 0 ? l * n : axis == 1 ? (l / dims_.x()) * dims_.x() * dims_.y() + l % dims_.x() : l;
          for (int i = 0; i < n; ++i) line[i] = near_[start + i * stride];
          int count = 0;
          for (int i = 0; i < std::min(n, kR); ++i) count += line[i];
          for (int i = 0; i < n; ++i) {
            if (i + kR < n) count += line[i + kR];
            if (i - kR - 1 >= 0) count -= line[i - kR - 1];
            near_[start + i * stride] = count > 0;
          }
        }
      });
    }
  }
  bool empty() const { return near_.empty(); }
  bool Near(const Eigen::Vector3f& p) const {
    const Eigen::Vector3i c = Cell(p);
    if ((c.array() < 0).any() || (c.array() >= dims_.array()).any()) return false;
    return near_[Index(c)] != 0;
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3f& p) const {
    const Eigen::Vector3f c = ((p - origin_) * inv_cell_).array().floor();
    return c.cwiseMax(-1.f).cwiseMin(1e5f).cast<int>();
  }
  size_t Index(const Eigen::Vector3i& c) const { return (static_cast<size_t>(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x(); }
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  float inv_cell_ = 1;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<uint8_t> near_;
};

class TsdfFusion final : public Fusion {
 public:
  explicit TsdfFusion(const TsdfFusionOptions& o) : o_(o), volume_(o.volume) {}

  void SetStaticModel(const std::vector<Eigen::Vector3f>& points) override {
    static_.Build(points, static_cast<float>(o_.static_skip_m));
  }

  void Integrate(const RgbdFrame& frame) override {
    if (frame.depth_m.empty()) return;  // no image: nothing to fuse
    const Image<float>* depth = &frame.depth_m;
    if (!static_.empty()) {
      MaskDepth(frame, [&](const Eigen::Vector3f& p) { return static_.Near(p); }, &masked_);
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
  NearModel static_;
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
