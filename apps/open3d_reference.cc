#include "apps/open3d_reference.h"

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

#endif

}  // namespace kinsim::harness
