#include "algorithms/frame.h"

#include <cmath>
#include <unordered_map>

namespace kinsim::algorithms {

PixelCloud CloudFromDepth(const Image<float>& depth_m, const PinholeCamera& camera) {
  PixelCloud cloud;
  size_t valid = 0;
  for (size_t i = 0; i < depth_m.size(); ++i) valid += depth_m.data()[i] > 0;
  cloud.points.reserve(valid);
  cloud.pixels.reserve(valid);
  for (int v = 0; v < depth_m.height(); ++v) {
    const float* row = depth_m.row(v);
    for (int u = 0; u < depth_m.width(); ++u) {
      if (!(row[u] > 0)) continue;
      cloud.points.push_back(camera.Unproject(u, v, row[u]));
      cloud.pixels.push_back(v * depth_m.width() + u);
    }
  }
  return cloud;
}

VoxelCloud VoxelGridFilter(const PixelCloud& cloud, float voxel_size_m) {
  KINSIM_DEMAND(voxel_size_m > 0);
  VoxelCloud out;
  out.voxel_of_point.resize(cloud.points.size());
  std::unordered_map<uint64_t, int> index;
  index.reserve(cloud.points.size() / 4 + 16);
  std::vector<Eigen::Vector3d> sums;
  std::vector<int> counts;
  const float inv = 1.0f / voxel_size_m;
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    // 21 bits per axis around the origin: +-10 km at 1 cm.
    const auto key_of = [&](float x) { return static_cast<uint64_t>(static_cast<int64_t>(std::floor(x * inv)) + (1 << 20)) & 0x1fffff; };
    const uint64_t key = key_of(p.x()) | (key_of(p.y()) << 21) | (key_of(p.z()) << 42);
    auto [it, inserted] = index.try_emplace(key, static_cast<int>(sums.size()));
    if (inserted) {
      sums.emplace_back(Eigen::Vector3d::Zero());
      counts.push_back(0);
    }
    sums[it->second] += p.cast<double>();
    ++counts[it->second];
    out.voxel_of_point[i] = it->second;
  }
  out.centroids.resize(sums.size());
  for (size_t k = 0; k < sums.size(); ++k) out.centroids[k] = (sums[k] / counts[k]).cast<float>();
  return out;
}

void RegisterColor(const RgbdFrame& frame, Image<Rgb8>* out) {
  const Image<float>& depth = frame.depth_m;
  if (out->width() != depth.width() || out->height() != depth.height()) *out = Image<Rgb8>(depth.width(), depth.height());
  const PinholeCamera& dc = frame.depth_camera;
  const PinholeCamera& rc = frame.rgb_camera;
  const Eigen::Matrix3f r = frame.rgb_from_depth.linear().cast<float>();
  const Eigen::Vector3f t = frame.rgb_from_depth.translation().cast<float>();
  const float fx = static_cast<float>(rc.fx), fy = static_cast<float>(rc.fy);
  const float cx = static_cast<float>(rc.cx), cy = static_cast<float>(rc.cy);
  const int w = frame.rgb.width(), h = frame.rgb.height();
  for (int v = 0; v < depth.height(); ++v) {
    const float* row = depth.row(v);
    Rgb8* o = out->row(v);
    for (int u = 0; u < depth.width(); ++u) {
      o[u] = Rgb8{0, 0, 0};
      if (!(row[u] > 0.f)) continue;
      const Eigen::Vector3f q = r * dc.Unproject(u, v, row[u]) + t;
      if (!(q.z() > 0.f)) continue;
      const float x = fx * q.x() / q.z() + cx + 0.5f, y = fy * q.y() / q.z() + cy + 0.5f;  // nearest pixel: floor(. + 0.5)
      if (!(x >= 0.f && y >= 0.f && x < w && y < h)) continue;
      o[u] = frame.rgb(static_cast<int>(x), static_cast<int>(y));
    }
  }
}

}  // namespace kinsim::algorithms
