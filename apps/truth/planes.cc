#include "apps/truth/truth.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "apps/eval/scoring.h"

namespace kinsim::harness {

PlaneTruth TruthFrame::MakePlanes() const {
  PlaneTruth t;
  const auto& ideal = frame_.ideal;
  const int w = ideal.depth_m.width(), h = ideal.depth_m.height();
  t.region.assign(static_cast<size_t>(w) * h, 0);
  const Eigen::Isometry3d& world_from_camera = truth_.world_from_depth[0];
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  // Rotation taking camera-frame normals into each planar object's frame.
  std::vector<Eigen::Matrix3f> object_from_camera(scenario_.objects.size());
  for (size_t i = 0; i < scenario_.objects.size(); ++i)
    object_from_camera[i] =
        (truth_.world_from_object[i].linear().transpose() * world_from_camera.linear()).cast<float>();
  std::vector<int> counts(8 * (scenario_.objects.size() + 1), 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int label = ideal.label(u, v);
      if (label == 0 || !(ideal.depth_m(u, v) > 0) || !(input_.depth_m(u, v) > 0)) continue;
      const sim::ObjectSpec& o = scenario_.objects[label - 1];
      if (!IsPlanar(o)) continue;
      const Eigen::Vector3f n = object_from_camera[label - 1] * ideal.normal_camera(u, v);
      int axis = 0;
      n.cwiseAbs().maxCoeff(&axis);
      const int face = 2 * axis + (n[axis] > 0);
      const int region = 8 * label + face;
      t.region[static_cast<size_t>(v) * w + u] = region;
      ++counts[region];
    }
  for (size_t r = 0; r < counts.size(); ++r) {
    if (counts[r] == 0) continue;
    if (counts[r] < kMinPlaneRegionPx) continue;
    const int label = static_cast<int>(r / 8), face = static_cast<int>(r % 8);
    const sim::ObjectSpec& o = scenario_.objects[label - 1];
    const int axis = face / 2;
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    a[axis] = (face % 2) ? 1.0 : -1.0;
    const double half = o.shape.kind == sim::ShapeSpec::Kind::kBox ? o.shape.size[axis] / 2 : 0.0;
    const Eigen::Isometry3d& world_from_object = truth_.world_from_object[label - 1];
    const Eigen::Vector3d n_c = camera_from_world.linear() * (world_from_object.linear() * a);
    const Eigen::Vector3d p_c = camera_from_world * (world_from_object * (a * half));
    Eigen::Vector4d plane(n_c.x(), n_c.y(), n_c.z(), -n_c.dot(p_c));
    if (plane[3] < 0) plane = -plane;
    t.planes.push_back({static_cast<int>(r), plane});
  }
  // Faces too small to count are no region.
  for (int& r : t.region)
    if (r && counts[r] < kMinPlaneRegionPx) r = 0;
  return t;
}

}  // namespace kinsim::harness
