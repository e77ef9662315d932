#include <algorithm>
#include <cmath>

#include "apps/truth/truth.h"
#include "core/check.h"

namespace kinsim::harness {

SurfaceTruth::SurfaceTruth(float spacing) {
  KINSIM_DEMAND(spacing > 0);
  samples_.spacing = spacing;
}

namespace {

bool SamePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) { return a.matrix() == b.matrix(); }

}  // namespace

void SurfaceTruth::Add(const TruthFrame& frame, const algorithms::RigFrame& rig) {
  const sim::FrameTruth& truth = frame.truth();
  const size_t sensors = rig.sensors.size();
  bool objects_moved = !truth.posed.empty() && std::any_of(truth.posed.begin(), truth.posed.end(),
                                                           [](const sim::PosedMesh& p) { return !p.positions.empty(); });
  if (last_objects_.size() != truth.world_from_object.size()) {
    objects_moved = true;
  } else {
    for (size_t o = 0; o < last_objects_.size(); ++o) objects_moved |= !SamePose(last_objects_[o], truth.world_from_object[o]);
  }
  last_objects_ = truth.world_from_object;
  if (last_pose_.size() < sensors) last_pose_.resize(sensors), added_.resize(sensors, 0);
  const double inv_cell = 1.0 / samples_.spacing;
  for (size_t k = 0; k < sensors; ++k) {
    const Eigen::Isometry3d& world_from_depth = truth.world_from_depth[k];
    if (added_[k] > 0 && !objects_moved && SamePose(last_pose_[k], world_from_depth)) continue;
    last_pose_[k] = world_from_depth, ++added_[k];
    const sim::SensorFrame& f = frame.sensor_frame(k);
    const algorithms::RgbdFrame& in = rig.sensors[k];
    const Image<float>& depth = f.ideal.depth_m;
    const PinholeCamera& dc = in.depth_camera;
    const PinholeCamera& rc = in.rgb_camera;
    const Eigen::Matrix3d r = world_from_depth.linear();
    const Eigen::Vector3d t = world_from_depth.translation();
    const Eigen::Isometry3d& rgb_from_depth = in.rgb_from_depth;
    const bool colour = !f.rgb_ideal.empty() && f.rgb.depth_m.width() == f.rgb_ideal.width();
    for (int v = 0; v < depth.height(); ++v)
      for (int u = 0; u < depth.width(); ++u) {
        const double z = depth(u, v);
        if (!(z > 0)) continue;
        const Eigen::Vector3d p_depth = dc.Unproject3d(u, v, z);
        const Eigen::Vector3d p = r * p_depth + t;
        const Eigen::Vector3d c = (p * inv_cell).array().floor();
        const uint64_t key = static_cast<uint64_t>(static_cast<int64_t>(c.x()) + (1 << 20)) |
                             static_cast<uint64_t>(static_cast<int64_t>(c.y()) + (1 << 20)) << 21 |
                             static_cast<uint64_t>(static_cast<int64_t>(c.z()) + (1 << 20)) << 42;
        if (!cells_.try_emplace(key, static_cast<uint32_t>(samples_.points.size())).second) continue;
        samples_.points.push_back(p.cast<float>());
        samples_.normals.push_back((r * f.ideal.normal_camera(u, v).cast<double>()).normalized().cast<float>());
        Eigen::Vector3f rgb = Eigen::Vector3f::Constant(-1);
        if (colour) {
          const Eigen::Vector3d q = rgb_from_depth * p_depth;
          if (q.z() > 0) {
            const Eigen::Vector2d px = rc.Project(q);
            const int x = static_cast<int>(std::floor(px.x() + 0.5)), y = static_cast<int>(std::floor(px.y() + 0.5));
            if (x >= 0 && y >= 0 && x < f.rgb_ideal.width() && y < f.rgb_ideal.height() &&
                std::abs(f.rgb.depth_m(x, y) - q.z()) < 0.01) {
              const Rgb8& c8 = f.rgb_ideal(x, y);
              rgb = Eigen::Vector3f(c8.r, c8.g, c8.b) / 255.f;
            }
          }
        }
        colors_.push_back(rgb);
        labels_.push_back(f.ideal.label(u, v));
      }
  }
}

}  // namespace kinsim::harness
