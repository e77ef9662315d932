#include "apps/open3d_reference.h"

#include "algorithms/frame.h"
#include "algorithms/fusion/fusion.h"
#include "core/check.h"

#ifdef KINSIM_HAVE_OPEN3D
#include <open3d/geometry/RGBDImage.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/pipelines/integration/ScalableTSDFVolume.h>
#endif

namespace kinsim::harness {

#ifdef KINSIM_HAVE_OPEN3D

class Open3dTsdf::Frame {
 public:
  std::shared_ptr<open3d::geometry::RGBDImage> rgbd;
};

struct Open3dTsdf::Impl {
  double depth_max_m;
  open3d::pipelines::integration::ScalableTSDFVolume volume;
};

bool Open3dTsdf::Available() { return true; }

Open3dTsdf::Open3dTsdf(double voxel_m, double truncation_m, double depth_max_m)
    : impl_(new Impl{depth_max_m, open3d::pipelines::integration::ScalableTSDFVolume(
                                      voxel_m, truncation_m, open3d::pipelines::integration::TSDFVolumeColorType::NoColor)}) {}

Open3dTsdf::~Open3dTsdf() = default;

std::shared_ptr<const Open3dTsdf::Frame> Open3dTsdf::Convert(const Image<float>& depth_m) const {
  open3d::geometry::Image depth, colour;
  depth.Prepare(depth_m.width(), depth_m.height(), 1, 4);
  colour.Prepare(depth_m.width(), depth_m.height(), 3, 1);
  for (int v = 0; v < depth_m.height(); ++v)
    for (int u = 0; u < depth_m.width(); ++u) *depth.PointerAt<float>(u, v) = depth_m(u, v);
  auto frame = std::make_shared<Frame>();
  // Depth in metres (scale 1), cut beyond depth_max_m as kinsim's volume cuts it.
  frame->rgbd = open3d::geometry::RGBDImage::CreateFromColorAndDepth(colour, depth, 1.0, impl_->depth_max_m, false);
  return frame;
}

void Open3dTsdf::Integrate(const Frame& frame, const PinholeCamera& camera, const Eigen::Isometry3d& world_from_depth) {
  const open3d::camera::PinholeCameraIntrinsic intrinsic(camera.width, camera.height, camera.fx, camera.fy, camera.cx,
                                                          camera.cy);
  impl_->volume.Integrate(*frame.rgbd, intrinsic, world_from_depth.inverse().matrix());
}

size_t Open3dTsdf::MeshTriangles() const { return impl_->volume.ExtractTriangleMesh()->triangles_.size(); }

namespace {

struct Open3dFusionOptions {
  double voxel_m = 0.01, truncation_m = 0.04, depth_max_m = 5;
  std::vector<algorithms::ParamField> Fields() {
    using algorithms::Above;
    return {{"voxel_m", &voxel_m, "voxel edge (m)", Above(0)},
            {"truncation_m", &truncation_m, "|signed distance| kept (m), at least voxel_m", Above(0)},
            {"depth_max_m", &depth_max_m, "farther depth pixels are not fused (m)", Above(0)}};
  }
  void Check() const {
    KINSIM_THROW_UNLESS(truncation_m >= voxel_m, "truncation_m: expected at least voxel_m (", voxel_m, "; got ", truncation_m, ")");
  }
};

/// Open3D's ScalableTSDFVolume with colour as a fusion variant: the depth and the colour
/// registered to it as kinsim's variants register it, Open3D's extrinsic depth_from_world.
class Open3dFusion final : public algorithms::Fusion {
 public:
  explicit Open3dFusion(const Open3dFusionOptions& o)
      : o_(o), volume_(o.voxel_m, o.truncation_m, open3d::pipelines::integration::TSDFVolumeColorType::RGB8) {}

  void SetStaticModel(const std::vector<Eigen::Vector3f>& points) override {
    KINSIM_THROW_UNLESS(points.empty(), "fusion.open3d: Open3D's volume leaves nothing out (no static model)");
  }

  void Integrate(const algorithms::RgbdFrame& frame) override {
    if (frame.depth_m.empty()) return;
    const int w = frame.depth_m.width(), h = frame.depth_m.height();
    open3d::geometry::Image depth, colour;
    depth.Prepare(w, h, 1, 4);
    colour.Prepare(w, h, 3, 1);
    const bool has_colour = !frame.rgb.empty();
    if (has_colour) algorithms::RegisterColor(frame, &registered_);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        *depth.PointerAt<float>(u, v) = frame.depth_m(u, v);
        const Rgb8 c = has_colour ? registered_(u, v) : Rgb8{128, 128, 128};
        *colour.PointerAt<uint8_t>(u, v, 0) = c.r, *colour.PointerAt<uint8_t>(u, v, 1) = c.g, *colour.PointerAt<uint8_t>(u, v, 2) = c.b;
      }
    const auto rgbd = open3d::geometry::RGBDImage::CreateFromColorAndDepth(colour, depth, 1.0, o_.depth_max_m, false);
    const PinholeCamera& k = frame.depth_camera;
    volume_.Integrate(*rgbd, open3d::camera::PinholeCameraIntrinsic(k.width, k.height, k.fx, k.fy, k.cx, k.cy),
                      frame.world_from_depth.inverse().matrix());
  }

  algorithms::ColoredMesh Mesh() const override {
    const auto mesh = volume_.ExtractTriangleMesh();
    algorithms::ColoredMesh out;
    for (const Eigen::Vector3d& p : mesh->vertices_) out.vertices.push_back(p.cast<float>());
    for (const Eigen::Vector3d& c : mesh->vertex_colors_) out.colors.push_back(c.cast<float>());
    out.triangles = mesh->triangles_;
    return out;
  }

 private:
  Open3dFusionOptions o_;
  mutable open3d::pipelines::integration::ScalableTSDFVolume volume_;  // extraction is not const in Open3D
  Image<Rgb8> registered_;
};

}  // namespace

void RegisterOpen3dFusion(algorithms::Registry& registry) {
  algorithms::AddVariant<algorithms::Fusion, Open3dFusion>(
      registry, "fusion.open3d",
      "Open3D 0.16's ScalableTSDFVolume with colour (the reference): every pixel alike, the distance along the ray",
      Open3dFusionOptions{});
}

#else

class Open3dTsdf::Frame {};
struct Open3dTsdf::Impl {};

bool Open3dTsdf::Available() { return false; }
Open3dTsdf::Open3dTsdf(double, double, double) {
  throw RuntimeError("Open3D is not built in: install libopen3d-dev and reconfigure");
}
Open3dTsdf::~Open3dTsdf() = default;
std::shared_ptr<const Open3dTsdf::Frame> Open3dTsdf::Convert(const Image<float>&) const { return nullptr; }
void Open3dTsdf::Integrate(const Frame&, const PinholeCamera&, const Eigen::Isometry3d&) {}
size_t Open3dTsdf::MeshTriangles() const { return 0; }
void RegisterOpen3dFusion(algorithms::Registry&) {}

#endif

}  // namespace kinsim::harness
